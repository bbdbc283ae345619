# Warnings are errors in everything we write (not in generated nanopb code, see nanopb.cmake).
add_library(milabot_warnings INTERFACE)
target_compile_options(milabot_warnings INTERFACE -Wall -Wextra -Werror -Wshadow -Wconversion
  -Wno-sign-conversion)
