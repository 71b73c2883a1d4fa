#include "pitlab/sim/render.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <unistd.h>
#include <fstream>
#include <sstream>
#include <thread>

#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/error.hpp"
#include "pitlab/core/text.hpp"
#include "pitlab/core/progress.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::sim {
namespace fs = std::filesystem;
namespace {

std::string pov(const Eigen::Vector3d& enu) { return fmt::format("<{:.17g}, {:.17g}, {:.17g}>", enu.x(), enu.z(), enu.y()); }

std::string quoted(const fs::path& p) {
  std::string s = "'";
  for (char c : p.string()) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return s + "'";
}


// The last `lines` lines of a log, joined into one line for an error message.
std::string tail(const std::string& text, std::size_t lines) {
  std::vector<std::string> all;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) all.push_back(l);
  std::string out;
  for (std::size_t i = all.size() > lines ? all.size() - lines : 0; i < all.size(); ++i) out += (out.empty() ? "" : " | ") + all[i];
  return out;
}

}  // namespace

std::string povray_camera(const Camera& c, const Pose& p) {
  const Eigen::Vector3d x = p.world_from_cam.col(0), y = p.world_from_cam.col(1), z = p.world_from_cam.col(2);
  const double w = c.width_px, h = c.height_px;
  const Eigen::Vector3d right = w * x, up = -h * (c.fx_px / c.fy_px) * y;
  const Eigen::Vector3d direction = c.fx_px * z + ((w - 1) / 2 - c.cx_px) * x + ((h - 1) / 2 - c.cy_px) * y * (c.fx_px / c.fy_px);
  return fmt::format("camera {{\n  perspective\n  location {}\n  right {}\n  up {}\n  direction {}\n}}\n", pov(p.centre),
                     pov(right), pov(up), pov(direction));
}

std::string povray_version() {
  FILE* f = popen("povray --version 2>&1", "r");
  if (!f) return {};
  std::string out;
  char buf[256];
  while (fgets(buf, sizeof buf, f)) out += buf;
  if (pclose(f) != 0) return {};
  const auto pos = out.find("POV-Ray");
  return pos == std::string::npos ? std::string() : out.substr(pos, out.find('\n', pos) - pos);
}

RenderStats render_images(const fs::path& scene_include, const std::vector<RenderJob>& jobs, const RenderOptions& o) {
  const std::string version = povray_version();
  if (version.empty()) throw Error("POV-Ray (the povray program) is not installed or does not run: run scripts/install-deps");
  if (!fs::exists(scene_include)) throw Error(fmt::format("{}: scene include not found", scene_include.string()));
  const fs::path include = fs::absolute(scene_include);
  const std::string scene_hash = fmt::format("{:016x}", fnv1a64(read_file(include)));
  fs::create_directories(o.cache_dir);
  RenderStats stats;
  std::atomic<int> rendered{0}, cached{0};
  const auto t0 = std::chrono::steady_clock::now();
  Progress progress("images rendered", jobs.size());
  const int threads = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  tbb::task_arena arena(threads);
  std::mutex first_error_mutex;
  std::string first_error;
  arena.execute([&] {
    tbb::parallel_for(std::size_t(0), jobs.size(), std::size_t(1), [&](std::size_t i) {
      const RenderJob& job = jobs[i];
      try {
        const std::string camera = povray_camera(job.camera, job.pose);
        const std::string flags = fmt::format("+W{} +H{} {} -D -V +FN +WT1", job.camera.width_px, job.camera.height_px,
                                              o.antialias >= 0 ? fmt::format("+A{:.4f} +AM2 +R{}", o.antialias, o.antialias_depth) : std::string("-A"));
        const std::string key = fmt::format("{:016x}", fnv1a64(scene_hash + "\n" + job.prelude + camera + flags + "\n" + version));
        const fs::path hit = o.cache_dir / (key + ".png");
        if (!fs::exists(hit)) {
          const fs::path work = o.cache_dir / fmt::format("tmp_{}_{}", ::getpid(), key);  // flights sharing the cache render apart
          fs::create_directories(work);
          std::ofstream(work / "view.pov") << "#version 3.7;\n" << job.prelude << "#include \"" << include.string() << "\"\n" << camera;
          const std::string cmd = fmt::format("cd {} && povray +Iview.pov +Oview.png {} >povray.log 2>&1", quoted(work), flags);
          if (std::system(cmd.c_str()) != 0 || !fs::exists(work / "view.png")) {
            const std::string log = fs::exists(work / "povray.log") ? read_file(work / "povray.log") : "";
            fs::remove_all(work);
            throw Error(fmt::format("povray failed on {} ({}): ...{}", job.name, (work / "view.pov").string(), tail(log, 6)));
          }
          fs::rename(work / "view.png", hit);  // atomic within the cache directory
          fs::remove_all(work);
          ++rendered;
        } else {
          ++cached;
        }
        AtomicOutput out(job.output_png);
        fs::copy_file(hit, out.temp_path(), fs::copy_options::overwrite_existing);
        out.commit();
      } catch (const std::exception& e) {
        const std::lock_guard lock(first_error_mutex);
        if (first_error.empty()) first_error = e.what();
      }
      progress.advance();
    });
  });
  progress.finish();
  if (!first_error.empty()) throw Error(first_error);
  stats.rendered = rendered;
  stats.cached = cached;
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace pitlab::sim
