// The `boxwood` command-line tool (tools/app.cpp holds the parser and the subcommand registry).
#include "app.h"

int main(int argc, char** argv) { return boxwood::cli::run_app(argc, argv); }
