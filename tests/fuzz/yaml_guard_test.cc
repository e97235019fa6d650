// common/util/yaml_guard.h, and every YAML reader (camera, marker set, face markers, client init
// file) refusing, through it, the inputs on which OpenCV 4.6's parser never returns
// (tests/fuzz/regressions, found by scripts/fuzz).
#include "common/util/yaml_guard.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>

#include "client/app/init_file.h"
#include "client/face/face_markers.h"
#include "common/camera/camera_io.h"
#include "common/markers/marker_set.h"

namespace mocap {
namespace {

namespace fs = std::filesystem;

std::string TempFile(const std::string& name, const std::string& bytes) {
  const std::string path = ::testing::TempDir() + "/yaml_guard_" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

// A string literal with its NUL bytes.
template <size_t N>
std::string Bytes(const char (&literal)[N]) {
  return std::string(literal, N - 1);
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

TEST(GuardYamlText, PutsAHeaderInFrontWhenThereIsNone) {
  const auto text = GuardYamlText("markers: [A, B]\n", "m.yaml");
  ASSERT_TRUE(text.ok()) << text.error();
  EXPECT_EQ(*text, "%YAML:1.0\nmarkers: [A, B]\n");
  const auto kept = GuardYamlText("%YAML 1.0\n---\nmarkers: [A]\n", "m.yaml");
  ASSERT_TRUE(kept.ok()) << kept.error();
  EXPECT_EQ(*kept, "%YAML 1.0\n---\nmarkers: [A]\n");
}

TEST(GuardYamlText, RefusesWhatHangsOpenCVNamingTheLine) {
  const std::pair<std::string, std::string> cases[] = {
      {Bytes("%YAML:1.0\nmarkers: [A\0B]\n"), "m.yaml: line 2: NUL byte"},
      {"%YAML:1.0\nmarkers: [A]\n%TAG ! x\n", "m.yaml: line 3: a '%' directive inside"},
      {"markers: [A]\n%x\n", "m.yaml: line 2: a '%' directive inside"},  // lines of the input
      {"%YAML:1.0_matrix:\n  rows: 3\n", "m.yaml: line 1: '%YAML:1.0_matrix:' is not a YAML"},
      {"%YAML\n", "is not a YAML header"},
      {"%YAML:1.0\n---[a]T\n-\n", "m.yaml: line 2: '---' must be alone on its line"},
      {"%YAML:1.0\n---\n# c\n        [a]T\n\n-\n", "m.yaml: line 4: expected a map of keys"},
      {"\n{a: 1}T\n-\n", "m.yaml: line 2: expected a map of keys"},
      {"- a\n", "m.yaml: line 1: expected a map of keys"},
      {"9a: 1\n", "m.yaml: line 1: expected a map of keys"},
  };
  for (const auto& [yaml, expected] : cases) {
    const auto text = GuardYamlText(yaml, "m.yaml");
    ASSERT_FALSE(text.ok()) << expected;
    EXPECT_NE(text.error().find(expected), std::string::npos) << text.error();
  }
}

TEST(GuardYamlText, AcceptsTheFilesWeWrite) {
  for (const char* yaml :
       {"%YAML:1.0\n---\nimage_width: 640\ncamera_matrix: !!opencv-matrix\n",
        "%YAML:1.0\n---\n# a comment\n\nmarkers: [A, B]\nbones: [[A, B]]\n",
        "markers:\n  - {name: A, x: 1, y: 2}\n", "\r\nrigid_nose : 1\r\n", "%YAML:1.0\n"}) {
    const auto text = GuardYamlText(yaml, "m.yaml");
    EXPECT_TRUE(text.ok()) << text.error();
  }
}

TEST(GuardYamlText, RefusesMoreThanTheLimit) {
  const auto text = GuardYamlText("a: " + std::string(kMaxYamlBytes, 'x'), "big.yaml");
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.error().find("big.yaml: 1048579 bytes of YAML, over the limit"), std::string::npos)
      << text.error();
}

TEST(ReadYamlFile, ReadsBoundedAndNamesTheFile) {
  const std::string good = TempFile("good.yaml", "%YAML:1.0\na: 1\n");
  const auto text = ReadYamlFile(good, "a test file");
  ASSERT_TRUE(text.ok()) << text.error();
  EXPECT_EQ(*text, "%YAML:1.0\na: 1\n");
  const auto missing = ReadYamlFile(good + ".missing", "a test file");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error(), good + ".missing: no such file");
  const std::string big = TempFile("big.yaml", std::string(kMaxYamlBytes + 1, '#'));
  const auto refused = ReadYamlFile(big, "a test file");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().find("1048577 bytes is too big for a test file"), std::string::npos)
      << refused.error();
  const auto folder = ReadYamlFile(::testing::TempDir(), "a test file");
  EXPECT_FALSE(folder.ok());
}

// Each reader, from a string and from a file, as the programs call them.
struct Reader {
  const char* name;
  std::function<std::string(const std::string& yaml)> from_string;  // "" when accepted
  std::function<std::string(const std::string& path)> from_file;
};

template <typename T>
std::string ErrorOf(const StatusOr<T>& result) {
  return result.ok() ? "" : result.error();
}

std::vector<Reader> Readers() {
  return {
      {"camera", [](const std::string& y) { return ErrorOf(ReadCameraFromString(y, "in.yaml")); },
       [](const std::string& p) { return ErrorOf(ReadCameraFile(p)); }},
      {"marker set",
       [](const std::string& y) { return ErrorOf(ReadMarkerSetFromString(y, "in.yaml")); },
       [](const std::string& p) { return ErrorOf(ReadMarkerSetFile(p)); }},
      {"face markers", [](const std::string& y) { return ErrorOf(ParseFaceMarkers(y, "in.yaml")); },
       [](const std::string& p) { return ErrorOf(ReadFaceMarkersFile(p)); }},
      {"init file", [](const std::string& y) { return ErrorOf(ReadInitFromString(y, "in.yaml")); },
       [](const std::string& p) { return ErrorOf(ReadInitFile(p)); }},
  };
}

TEST(YamlReaders, EveryReaderRefusesTheInputsThatHangOpenCV) {
  const fs::path regressions = fs::path(MOCAP_SOURCE_DIR) / "tests/fuzz/regressions";
  int hangs = 0;
  for (const auto& entry : fs::directory_iterator(regressions)) {
    const std::string file = entry.path().filename().string();
    if (file.find("_hang_") == std::string::npos) continue;
    ++hangs;
    const std::string yaml = ReadBytes(entry.path());
    const std::string path = TempFile(file, yaml);
    for (const Reader& reader : Readers()) {
      const std::string from_string = reader.from_string(yaml);
      EXPECT_NE(from_string.find("in.yaml: line "), std::string::npos)
          << reader.name << ", " << file << ": " << from_string;
      const std::string from_file = reader.from_file(path);
      EXPECT_NE(from_file.find(path + ": line "), std::string::npos)
          << reader.name << ", " << file << ": " << from_file;
    }
  }
  EXPECT_GE(hangs, 2);
}

TEST(YamlReaders, EveryReaderRefusesANulByteAndAHugeFile) {
  const std::string nul = Bytes("%YAML:1.0\nmarkers: [\0]\n");
  const std::string nul_path = TempFile("nul.yaml", nul);
  const std::string big_path = TempFile("huge.yaml", "%YAML:1.0\n" + std::string(2 << 20, '#'));
  for (const Reader& reader : Readers()) {
    EXPECT_NE(reader.from_string(nul).find("in.yaml: line 2: NUL byte"), std::string::npos)
        << reader.name;
    EXPECT_NE(reader.from_file(nul_path).find("line 2: NUL byte"), std::string::npos)
        << reader.name;
    EXPECT_NE(reader.from_file(big_path).find("bytes is too big for"), std::string::npos)
        << reader.name;
  }
}

}  // namespace
}  // namespace mocap
