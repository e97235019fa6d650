#include "calib/commands.h"

#include <iostream>
#include <sstream>

namespace mocap::calib {

void AddCommonFlags(po::options_description& options, CommonFlags* flags) {
  options.add_options()
      ("json", po::bool_switch(&flags->json), "print a machine-readable JSON summary on stdout")
      ("report", po::value(&flags->report_png)->value_name("FILE.png"),
       "write a picture of the result (error bars, worst view, rig top view)");
}

int Fail(const std::string& sub, const std::string& message) {
  std::cerr << "mocap-calib " << sub << ": " << message << std::endl;
  return 1;
}

void PrintSummary(const CommonFlags& flags, const nlohmann::json& json, const std::string& text) {
  if (flags.json) {
    std::cout << json.dump(2) << std::endl;
  } else {
    std::cout << text << std::flush;
  }
}

bool ParseVector3(const std::string& text, double* x, double* y, double* z) {
  std::istringstream in(text);
  char c1 = 0, c2 = 0;
  std::string rest;
  return static_cast<bool>(in >> *x >> c1 >> *y >> c2 >> *z) && c1 == ',' && c2 == ',' &&
         !(in >> rest);
}

}  // namespace mocap::calib
