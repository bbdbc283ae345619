# AddressSanitizer + UBSan for the native test build; any finding aborts the test.
add_library(milabot_sanitizers INTERFACE)
if(MILABOT_SANITIZE)
  target_compile_options(milabot_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(milabot_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
