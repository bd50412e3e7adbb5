// libFuzzer target for the scene and grains loaders (issue 14): any bytes, as a scene file
// (first byte odd) or as the grains file of a valid scene (first byte even), must load or
// raise SceneError; anything else (another exception, a crash, a leak, a hang) is a bug.
// Built by `make fuzz` with clang -fsanitize=fuzzer,address; built without libFuzzer
// (FUZZ_REPLAY) it replays the corpus files given as arguments, as a ctest.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>

#include "errors.hpp"
#include "scene.hpp"

namespace {

const char* kScene = R"(name = "fuzz"
thickness = 0.01
duration = 0.01
output_interval = 0.001
[material]
density = 1000.0
friction = 0.2
[box]
width = 0.04
[grains]
file = "g.grains.csv"
)";

const std::string& dir() {
  static const std::string d = [] {
    char t[] = "/tmp/dem2d-fuzz-XXXXXX";
    if (!mkdtemp(t)) throw std::runtime_error("mkdtemp");
    return std::string(t);
  }();
  return d;
}

void put(const std::string& path, const char* data, size_t n) {
  std::ofstream(path, std::ios::binary).write(data, static_cast<std::streamsize>(n));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const char* body = reinterpret_cast<const char*>(data) + 1;
  std::string scene = dir() + "/s.toml";
  if (data[0] & 1) {
    put(scene, body, size - 1);
  } else {
    put(dir() + "/g.grains.csv", body, size - 1);
    put(scene, kScene, std::string(kScene).size());
  }
  try {
    dem2d::load_scene(scene, {});
  } catch (const dem2d::SceneError&) {
  }
  return 0;
}

#ifdef FUZZ_REPLAY
int main(int argc, char** argv) {
  int n = 0;
  for (int k = 1; k < argc; ++k) {
    std::ifstream f(argv[k], std::ios::binary);
    std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(reinterpret_cast<const uint8_t*>(s.data()), s.size());
    ++n;
  }
  std::printf("%d inputs replayed\n", n);
  return 0;
}
#endif
