#pragma once
/// \file error.h
/// Exceptions for user mistakes. The CLI maps InvalidArgument to exit status 2 and every
/// other Error to exit status 1 (DESIGN.md s.5); Python maps them to ValueError / OSError.
#include <stdexcept>
#include <string>

namespace boxwood {

/// Base of every error boxwood reports to a user. what() is one line, naming the file,
/// line or parameter and what is wrong.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Bad usage: an unknown name or an out-of-range value for an option or parameter.
class InvalidArgument : public Error {
public:
    using Error::Error;
};

/// A file that cannot be opened or read (missing, unreadable, a directory).
class IoError : public Error {
public:
    using Error::Error;
};

/// A file that was read but is malformed; the message holds "file:line: what".
class ParseError : public Error {
public:
    using Error::Error;
};

}  // namespace boxwood
