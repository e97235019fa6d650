// `mocap-calib synth-rig`: writes a virtual rig (calib/synth_rig.h) as DIR/cam0.yaml ...
#include <filesystem>

#include "calib/commands.h"
#include "calib/rig_summary.h"
#include "calib/synth_rig.h"
#include "calib/board.h"
#include "common/camera/camera_io.h"

namespace mocap::calib {

int RunSynthRig(int argc, char** argv) {
  const std::string sub = "synth-rig";
  SynthRigOptions o;
  std::string look_at = "0,0,1", size = "640x480", out_dir;
  CommonFlags common;
  po::options_description options("mocap-calib synth-rig options");
  options.add_options()
      ("cameras", po::value(&o.cameras)->default_value(5), "number of cameras")
      ("radius", po::value(&o.radius_m)->default_value(6.0), "circle radius (m)")
      ("height", po::value(&o.height_m)->default_value(2.0), "camera height above the floor (m)")
      ("look-at", po::value(&look_at)->default_value(look_at), "point every camera looks at, X,Y,Z (m)")
      ("size", po::value(&size)->default_value(size), "image size WxH (px)")
      ("hfov", po::value(&o.hfov_deg)->default_value(70.0), "horizontal field of view (degrees)")
      ("distortion", po::value(&o.k1)->default_value(0.0), "radial distortion k1 of every camera")
      ("jitter", po::bool_switch(&o.jitter),
       "perturb centres (up to 5 cm per axis) and directions (up to 1 degree per axis)")
      ("seed", po::value(&o.seed)->default_value(1), "seed of --jitter")
      ("output,o", po::value(&out_dir)->required()->value_name("DIR"), "output folder");
  AddCommonFlags(options, &common);
  ParseCommandLineOrExit(argc, argv, 2, "mocap-calib " + sub,
                         "Usage: mocap-calib synth-rig [options] -o DIR\n"
                         "Writes DIR/cam0.yaml ... evenly on a circle around the look-at point "
                         "(world metres, Z up).",
                         options);
  double x = 0, y = 0, z = 0;
  if (!ParseVector3(look_at, &x, &y, &z))
    return UsageError("mocap-calib " + sub, "bad --look-at '" + look_at + "': expected X,Y,Z");
  o.look_at_in_world = {x, y, z};
  auto image_size = ParseImageSize(size);
  if (!image_size) return UsageError("mocap-calib " + sub, image_size.error());
  o.image_width = image_size->width;
  o.image_height = image_size->height;
  auto rig = MakeSynthRig(o);
  if (!rig) return Fail(sub, rig.error());

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return Fail(sub, out_dir + ": cannot create folder: " + ec.message());
  std::vector<NamedCamera> named;
  for (size_t i = 0; i < rig->size(); ++i) {
    named.push_back({"cam" + std::to_string(i), (*rig)[i]});
    const std::string path = (std::filesystem::path(out_dir) / (named.back().name + ".yaml")).string();
    Status written = WriteCameraFile(path, (*rig)[i]);
    if (!written) return Fail(sub, written.error());
  }
  nlohmann::json json = RigSummaryJson(named);
  json["output_dir"] = out_dir;
  PrintSummary(common, json,
               "wrote " + std::to_string(named.size()) + " cameras to " + out_dir + "\n" +
                   RigSummaryText(named));
  return 0;
}

}  // namespace mocap::calib
