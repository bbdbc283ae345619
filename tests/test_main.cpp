// Shared entry point of every native test suite (CMake links it into each suite; PlatformIO
// compiles files at the root of test_dir into every suite).
#include <gmock/gmock.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleMock(&argc, argv);
  return RUN_ALL_TESTS();
}
