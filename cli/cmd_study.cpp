// pitlab study STUDY.yaml -o DIR [--from STAGE]: an end-to-end accuracy study (cli/study.hpp);
// pitlab compare REPORT.json... [-o DIR]: headline metrics of several reports side by side.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <memory>

#include "command.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/config.hpp"
#include "pitlab/reports/html.hpp"
#include "study.hpp"

namespace pitlab::cli {
namespace fs = std::filesystem;

Runner add_study(CLI::App& app) {
  auto* sub = app.add_subcommand("study", "run an accuracy study end to end: scene, flight, reconstruction, georeferencing, DSM, volume, report");
  auto file = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto o = std::make_shared<study::RunOptions>();
  sub->add_option("STUDY", *file, "study YAML, e.g. scenes/studies/pool.yaml")->required();
  sub->add_option("-o,--output", *out, "study folder (one subfolder per stage; re-runs skip unchanged stages)")->required();
  sub->add_option("--from", o->from, fmt::format("re-run from this stage on even if unchanged: {}", fmt::join(study::stage_names(), ", ")));
  sub->add_flag("--dry-run", o->dry_run, "list the stages, their commands and which would run; run nothing (writes only config/)");
  sub->add_option("--shared-cache", o->shared_cache, "stage folders shared with other studies (a sweep's runs): reused by stage key, stored after running");
  return [=, &app]() {
    // The stages run as child processes: they get the global options this process was given.
    if (const auto* l = app.get_option("--log-level"); !l->empty()) o->log_level = l->as<std::string>();
    if (const auto* t = app.get_option("--threads"); !t->empty()) o->threads = t->as<int>();
    const study::Study s = study::load_study(*file);
    return study::run_study(s, *out, *o);
  };
}

Runner add_compare(CLI::App& app) {
  auto* sub = app.add_subcommand("compare", "compare the headline metrics of study reports side by side (table, CSV, HTML)");
  auto files = std::make_shared<std::vector<std::string>>();
  auto labels = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  sub->add_option("REPORTS", *files, "report.json files of pitlab studies")->required();
  sub->add_option("--label", *labels, "a column label per report (default: each report's study name)");
  sub->add_option("-o,--output", *out, "write comparison.csv and comparison.html into this folder");
  return [=]() {
    std::vector<nlohmann::json> reports;
    std::vector<std::string> names = *labels;
    if (!names.empty() && names.size() != files->size())
      throw Error(fmt::format("compare: {} labels for {} reports", names.size(), files->size()));
    for (const auto& f : *files) {
      reports.push_back(read_json(f));
      reports::check_report_schema(reports.back(), f);
      if (labels->empty()) names.push_back(reports.back()["study"].value("name", f));
    }
    const reports::Comparison c = reports::compare_reports(reports, names);
    fmt::print("{}", c.text);
    if (!out->empty()) {
      fs::create_directories(*out);
      write_text_atomically(fs::path(*out) / "comparison.csv", c.csv);
      write_text_atomically(fs::path(*out) / "comparison.html", c.html);
      fmt::print("wrote:   {}\n         {}\n", (fs::path(*out) / "comparison.csv").string(), (fs::path(*out) / "comparison.html").string());
    }
    return 0;
  };
}

}  // namespace pitlab::cli
