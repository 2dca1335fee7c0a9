#pragma once
// Where the plot scripts and the replay page's template are. An installed robomill
// (cmake --install) carries them in PREFIX/share/robomill/tools beside its bin/ and uses those;
// a build tree uses the source tree's tools/ (ROBOMILL_TOOLS_DIR, set by the build).
#include <filesystem>
#include <string>

namespace robomill {

inline std::string tools_directory() {
  namespace fs = std::filesystem;
  static const std::string dir = [] {
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      const fs::path installed = exe.parent_path().parent_path() / "share" / "robomill" / "tools";
      if (fs::exists(installed / "plot_run.py", ec)) return installed.string();
    }
#ifdef ROBOMILL_TOOLS_DIR
    return std::string(ROBOMILL_TOOLS_DIR);
#else
    return std::string();  // a program of the user's: only an installed robomill has them
#endif
  }();
  return dir;
}

}  // namespace robomill
