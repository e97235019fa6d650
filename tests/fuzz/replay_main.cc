// Replay driver for the fuzz targets when libFuzzer is not used: runs LLVMFuzzerTestOneInput on
// every file named on the command line (or found in the folders named), then on truncations of
// each, and reports how many inputs ran. Exit 0 unless an input crashes the target.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

void RunFile(const std::filesystem::path& path, size_t* runs) {
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
  LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
  ++*runs;
  const size_t step = bytes.size() / 64 + 1;
  for (size_t cut = 0; cut < bytes.size(); cut += step) {
    LLVMFuzzerTestOneInput(bytes.data(), cut);
    ++*runs;
  }
}

}  // namespace

int main(int argc, char** argv) {
  size_t runs = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path path(argv[i]);
    if (std::filesystem::is_directory(path)) {
      for (const auto& entry : std::filesystem::recursive_directory_iterator(path))
        if (entry.is_regular_file()) RunFile(entry.path(), &runs);
    } else {
      RunFile(path, &runs);
    }
  }
  std::printf("%zu inputs ran\n", runs);
  return 0;
}
