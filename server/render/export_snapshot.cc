#include "server/render/export_snapshot.h"

#include <filesystem>
#include <iostream>
#include <map>

#include "server/export/export_command.h"
#include "server/export/take_export.h"
#include "server/render/snapshot.h"
#include "server/take/journal_file.h"
#include "server/take/journal_format.h"
#include "server/take/take_folder.h"

namespace mocap {
namespace {

class CameraCollector : public take::JournalVisitor {
 public:
  void OnCamera(const take::JournalCamera& c) override { by_slot_[c.slot] = {c.name, c.camera_m}; }
  std::vector<NamedCamera> cameras() const {
    std::vector<NamedCamera> out;
    for (const auto& [slot, camera] : by_slot_) out.push_back(camera);
    return out;
  }

 private:
  std::map<int, NamedCamera> by_slot_;
};

StatusOr<std::vector<NamedCamera>> JournalledCameras(const std::string& take_dir) {
  auto file = take::MappedFile::Open(take::JournalPath(take_dir));
  if (!file.ok()) return Error{file.error()};
  CameraCollector collector;
  take::ScanJournal((*file)->data(), (*file)->size(), &collector);
  return collector.cameras();
}

int RenderSnapshot(const LoadedTake& loaded, const SnapshotRequest& request) {
  auto fail = [](const std::string& why) {
    std::cerr << "mocap-export: " << why << std::endl;
    return 1;
  };
  if (request.output_png.empty()) return fail("--snapshot needs -o FILE.png");
  auto cameras = JournalledCameras(loaded.dir);
  if (!cameras.ok()) return fail(cameras.error());
  auto frame = FrameFromTake(loaded.take, request.frame);
  if (!frame.ok()) return fail("--snapshot " + frame.error());
  SnapshotOptions options;
  options.hud.recording = "take " + std::filesystem::path(loaded.dir).filename().string() +
                         " frame " + std::to_string(request.frame);
  options.hud.fps = loaded.take.frame_rate_hz;
  Status written = WriteFrameSnapshot(request.output_png, *frame, loaded.marker_set, *cameras,
                                      request.view, options);
  if (!written.ok()) return fail(written.error());
  std::cerr << "mocap-export: wrote " << request.output_png << " (frame " << request.frame
            << ", view " << request.view << ")" << std::endl;
  return 0;
}

}  // namespace

void RegisterRendererSnapshotHook() { RegisterExportSnapshotHook(RenderSnapshot); }

}  // namespace mocap
