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
#include "pitlab/core/process.hpp"
#include "pitlab/core/progress.hpp"
#include "pitlab/core/rng.hpp"

namespace pitlab::sim {
namespace fs = std::filesystem;
namespace {

std::string pov(const Eigen::Vector3d& enu) { return fmt::format("<{:.17g}, {:.17g}, {:.17g}>", enu.x(), enu.z(), enu.y()); }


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
  ProcessOptions o;
  o.capture = true;
  const ProcessResult r = run_process({"povray", "--version"}, o);
  if (r.exit_code != 0) return {};
  const std::string& out = r.output;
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
        std::vector<std::string> flags{fmt::format("+W{}", job.camera.width_px), fmt::format("+H{}", job.camera.height_px)};
        if (o.antialias >= 0)
          flags.insert(flags.end(), {fmt::format("+A{:.4f}", o.antialias), "+AM2", fmt::format("+R{}", o.antialias_depth)});
        else
          flags.push_back("-A");
        flags.insert(flags.end(), {"-D", "-V", "+FN", "+WT1"});
        const std::string key = fmt::format("{:016x}", fnv1a64(scene_hash + "\n" + job.prelude + camera + fmt::format("{}", fmt::join(flags, " ")) + "\n" + version));
        const fs::path hit = o.cache_dir / (key + ".png");
        if (!fs::exists(hit)) {
          const fs::path work = o.cache_dir / fmt::format("tmp_{}_{}", ::getpid(), key);  // flights sharing the cache render apart
          fs::create_directories(work);
          // The scene is linked in as scene.inc: no path of the user's goes into the .pov file (POV-Ray
          // limits its strings to 256 characters, and its quoting is its own).
          fs::create_symlink(include, work / "scene.inc");
          std::ofstream(work / "view.pov") << "#version 3.7;\n" << job.prelude << "#include \"scene.inc\"\n" << camera;
          std::vector<std::string> argv{"povray", "+Iview.pov", "+Oview.png"};
          argv.insert(argv.end(), flags.begin(), flags.end());
          ProcessOptions run;
          run.cwd = work;
          run.output = work / "povray.log";
          if (run_process(argv, run).exit_code != 0 || !fs::exists(work / "view.png")) {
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
