#pragma once
/// \file app.h
/// The whole `boxwood` command line as a function, for main() and for the fuzz harness.

namespace boxwood::cli {

/// Parses argv over every registered subcommand and runs the chosen one. Returns the exit
/// status (0 success, 2 bad usage, 1 other failure) after writing any error as one line on
/// stderr; never throws. With `parse_only`, stops after a successful parse and returns 0.
int run_app(int argc, char** argv, bool parse_only = false);

}  // namespace boxwood::cli
