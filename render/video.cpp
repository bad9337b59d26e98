// mp4 movies through ffmpeg (H.264, yuv420p, even sizes), written to a temporary name and renamed.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "microbed/render/render.hpp"
#include "microbed/shell.hpp"

namespace microbed::render {

namespace fs = std::filesystem;

bool have_ffmpeg() {
  return !shell::find_in_path("ffmpeg").empty();
}

std::string ffmpeg_mp4_command(const std::string& input, const fs::path& out) {
  return "ffmpeg -loglevel error -nostdin -y " + input +
         " -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -f mp4 " +
         shell::quote(out.string());
}

fs::path video_temp_name(const fs::path& target) {
  std::string name = ".";
  name += target.stem().string();
  name += ".tmp.";
  name += std::to_string(::getpid());
  name += ".mp4";
  return target.parent_path() / name;
}

std::string mp4_from_frames(const fs::path& dir, int fps, const fs::path& target) {
  const fs::path tmp = video_temp_name(target);
  const std::string cmd = ffmpeg_mp4_command("-framerate " + std::to_string(fps) + " -i " +
                                                 shell::quote((dir / "frame_%06d.png").string()),
                                             tmp) +
                          " </dev/null";
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  if (rc == 0) fs::rename(tmp, target, ec);
  if (rc != 0 || ec) {
    fs::remove(tmp, ec);
    return "ffmpeg failed (status " + std::to_string(rc) + ")";
  }
  return {};
}

}  // namespace microbed::render
