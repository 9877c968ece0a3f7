# boxwood_warnings: warning flags and the ISA / sanitizer switches, applied per target.
add_library(boxwood_warnings INTERFACE)
target_compile_options(boxwood_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
# g++ contracts a*b - c*d into an FMA by default in C++, which breaks the antisymmetry of the
# watertight test's edge functions: rays then leak through shared edges (tests/unit/test_triangle.cpp).
target_compile_options(boxwood_warnings INTERFACE -ffp-contract=off)
if(BOXWOOD_NATIVE)
  # Build for this machine's ISA. No -ffast-math anywhere: traversal relies on IEEE inf/NaN rules.
  target_compile_options(boxwood_warnings INTERFACE -march=native)
endif()
if(BOXWOOD_SANITIZE)
  target_compile_options(boxwood_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(boxwood_warnings INTERFACE -fsanitize=address,undefined)
endif()
