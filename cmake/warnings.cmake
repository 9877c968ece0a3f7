# boxwood_warnings: warning flags and the ISA / sanitizer switches, applied per target.
add_library(boxwood_warnings INTERFACE)
target_compile_options(boxwood_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  target_compile_options(boxwood_warnings INTERFACE -Wno-unknown-warning-option)
endif()
# g++ 12 reports a false -Wrestrict inside std::string concatenation at -O3 (GCC PR 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
  target_compile_options(boxwood_warnings INTERFACE -Wno-restrict)
endif()
# g++ contracts a*b - c*d into an FMA by default in C++, which breaks the antisymmetry of the
# watertight test's edge functions: rays then leak through shared edges (tests/unit/test_triangle.cpp).
target_compile_options(boxwood_warnings INTERFACE -ffp-contract=off)
# sqrt need not set errno: without this every std::sqrt carries a branch to the libm call.
# Results are unchanged (unlike -ffast-math, which we never use).
target_compile_options(boxwood_warnings INTERFACE -fno-math-errno)
if(BOXWOOD_NATIVE)
  # Build for this machine's ISA. No -ffast-math anywhere: traversal relies on IEEE inf/NaN rules.
  target_compile_options(boxwood_warnings INTERFACE -march=native)
endif()
if(BOXWOOD_SANITIZE)
  # UBSan's object-size check is left out: ASan catches the same out-of-bounds accesses at run
  # time, and the check stops clang inlining small accessors (Vec3::operator[], BBox::extend),
  # which made the sanitized suite several times slower in the builders and brute force.
  target_compile_options(boxwood_warnings INTERFACE -fsanitize=address,undefined -fno-sanitize=object-size
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(boxwood_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(BOXWOOD_FUZZ)
  target_compile_options(boxwood_warnings INTERFACE -fsanitize=fuzzer-no-link)
endif()
