// Loads holdfast-ceres-problem.so (problem_backend.h). The one file of
// control/ that touches the file system: it loads code, not data, and only
// when an Mpc is built with the ceres::Problem back end.
#include <dlfcn.h>

#include <mutex>
#include <stdexcept>

#include "common/control/problem_backend.h"
#include "common/util/install_layout.h"

namespace holdfast::control {

std::string problemModulePath(const std::string& executable_dir) {
  return executable_dir + "/" + kProblemModuleFile;
}

std::unique_ptr<ProblemBackend> makeProblemBackend() {
  static std::mutex m;
  static MakeProblemBackend make = nullptr;
  static std::string error;
  static const std::string path = problemModulePath(util::executableDirectory());
  const std::lock_guard<std::mutex> lock(m);
  if (make == nullptr && error.empty()) {
    const std::string what = "solver \"problem\" (a ceres::Problem, also used by bound_handling \"ceres_bounds\") needs " + path;
    if (void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL); h == nullptr) {
      const char* e = dlerror();
      error = what + ", which did not load: " + (e != nullptr ? e : "unknown error");
    } else if (void* sym = dlsym(h, kProblemModuleEntry); sym == nullptr) {
      error = what + ", which has no " + kProblemModuleEntry;
    } else {
      make = reinterpret_cast<MakeProblemBackend>(sym);
    }
  }
  if (make == nullptr) throw std::runtime_error(error);
  std::unique_ptr<ProblemBackend> b(make(kProblemModuleAbi));
  if (b == nullptr) {
    throw std::runtime_error(path + " is from a build with another interface (kProblemModuleAbi " +
                             std::to_string(kProblemModuleAbi) + "): rebuild or reinstall Holdfast");
  }
  return b;
}

}  // namespace holdfast::control
