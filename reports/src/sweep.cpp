#include "pitlab/reports/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "figures.hpp"
#include "pitlab/core/atomic_file.hpp"
#include "pitlab/core/quote.hpp"

namespace pitlab::reports {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string text_of(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

// The distinct values an axis took over the sweep's (non-budget) runs, in order of appearance,
// sorted when numeric.
std::vector<json> axis_values(const json& sweep, const std::string& key) {
  std::vector<json> out;
  for (const auto& r : sweep.at("runs")) {
    if (!r.at("budget").get<std::string>().empty() || !r.at("values").contains(key)) continue;
    const json& v = r.at("values").at(key);
    if (std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  if (std::all_of(out.begin(), out.end(), [](const json& v) { return v.is_number(); }))
    std::sort(out.begin(), out.end(), [](const json& a, const json& b) { return a.get<double>() < b.get<double>(); });
  return out;
}

struct Stats {
  int n = 0;
  double mean = 0, sd = 0;
};

Stats stats(const std::vector<double>& v) {
  Stats s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= s.n;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = s.n > 1 ? std::sqrt(ss / (s.n - 1)) : 0.0;
  return s;
}

// One metric against one axis: the mean over the runs at each value with +- 1 sd bars (the
// Monte Carlo spread: repetitions and the axes not shown), one line per value of the series axis,
// and every run as a dot.
std::string metric_chart(const json& sweep, const std::string& metric, const std::string& axis, const std::string& series) {
  const std::vector<json> xs = axis_values(sweep, axis);
  const bool numeric = std::all_of(xs.begin(), xs.end(), [](const json& v) { return v.is_number(); });
  const std::vector<json> groups = series.empty() ? std::vector<json>{json(nullptr)} : axis_values(sweep, series);
  auto x_of = [&](const json& v) {
    if (numeric) return v.get<double>();
    return static_cast<double>(std::find(xs.begin(), xs.end(), v) - xs.begin());
  };
  std::vector<std::pair<std::string, std::string>> data;
  std::string plot, dots;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::string d;
    for (const auto& x : xs) {
      std::vector<double> v;
      for (const auto& r : sweep.at("runs")) {
        if (!r.at("budget").get<std::string>().empty() || !r.at("metrics").contains(metric) || r.at("values").value(axis, json()) != x) continue;
        if (!series.empty() && r.at("values").value(series, json()) != groups[g]) continue;
        v.push_back(r.at("metrics").at(metric).get<double>());
        dots += fmt::format("{} {}\n", x_of(x), v.back());
      }
      if (v.empty()) continue;
      const Stats s = stats(v);
      d += fmt::format("{} {} {}\n", x_of(x), s.mean, s.sd);
    }
    if (d.empty()) continue;
    const std::string file = fmt::format("series{}.dat", g);
    data.emplace_back(file, d);
    const std::string title = series.empty() ? "mean +- 1 sd" : fmt::format("{} = {}", series, text_of(groups[g]));
    plot += fmt::format("{}'{}' using 1:2:3 with yerrorlines lw 2 title {}", plot.empty() ? "" : ", ", file, gnuplot_string(title));
  }
  if (plot.empty()) return "";
  data.emplace_back("runs.dat", dots);
  plot += ", 'runs.dat' using 1:2 with points pt 7 ps 0.4 lc rgb '#999999' title 'runs'";
  std::string xt;
  if (!numeric) {
    xt = "set xtics (";
    for (std::size_t i = 0; i < xs.size(); ++i) xt += fmt::format("{}{} {}", i ? ", " : "", gnuplot_string(text_of(xs[i])), i);
    xt += ")\nset xrange [-0.5:" + fmt::format("{}", xs.size() - 0.5) + "]\n";
  } else if (xs.size() > 1) {
    const double lo = xs.front().get<double>(), hi = xs.back().get<double>(), pad = 0.05 * (hi - lo);
    xt = fmt::format("set xrange [{}:{}]\n", lo - pad, hi + pad);
  }
  // noenhanced: the keys' underscores are text, not subscripts.
  const std::string script =
      fmt::format("set termoption noenhanced\nset key outside right top\nset grid\nset xlabel {}\nset ylabel {}\n{}plot {}\n", gnuplot_string(axis),
                  gnuplot_string(metric), xt, plot);
  return gnuplot_chart(script, data, 760, 360, metric + " against " + axis);
}

// The error budget of one metric as bars: the RMS with every source off, with each source (alone
// on, or off, by the budget's mode) and with all on.
std::string budget_chart(const std::string& metric, const json& v) {
  const bool on = v.value("mode", "off") == "on";
  std::string d = fmt::format("\"every source off\" {}\n", v.at("rms_none").get<double>());
  for (const auto& src : v.at("sources"))
    d += fmt::format("{} {}\n", gnuplot_data_string(fmt::format("{} {}", on ? "only" : "without", src.at("name").get<std::string>())),
                     src.at(on ? "rms_alone" : "rms_without").get<double>());
  d += fmt::format("\"all sources on\" {}\n", v.at("rms_all").get<double>());
  const std::string script = fmt::format(
      "set termoption noenhanced\nset style fill solid 0.6\nset boxwidth 0.7\nset grid ytics\nset yrange [0:*]\n"
      "set xtics rotate by -30\nset ylabel {}\nunset key\nplot 'budget.dat' using 0:2:xtic(1) with boxes lc rgb '#4a7ab5'\n",
      gnuplot_string("RMS of " + metric));
  return gnuplot_chart(script, {{"budget.dat", d}}, 760, 340, "error budget of " + metric);
}

}  // namespace

void write_sweep_html(const json& sweep, const fs::path& path) {
  std::string html = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>pitlab sweep: {}</title>\n<style>{}</style>\n</head>\n<body>\n"
      "<h1>pitlab sweep: {}</h1>\n",
      xml_escape(sweep.value("name", "")), kReportStyle, xml_escape(sweep.value("name", "")));
  const json& counts = sweep.at("counts");
  std::string s = "<table>\n";
  s += fmt::format("<tr><td class=\"l\">runs</td><td>{}</td></tr>\n<tr><td class=\"l\">finished</td><td>{}</td></tr>\n"
                   "<tr><td class=\"l\">failed</td><td>{}</td></tr>\n<tr><td class=\"l\">not run yet</td><td>{}</td></tr>\n",
                   num(find(counts, "runs")), num(find(counts, "ok")), num(find(counts, "failed")), num(find(counts, "not_run")));
  s += fmt::format("<tr><td class=\"l\">design</td><td>{}</td></tr>\n<tr><td class=\"l\">repetitions</td><td>{}</td></tr>\n"
                   "<tr><td class=\"l\">seeds</td><td>{} (sweep seed {})</td></tr>\n</table>\n",
                   xml_escape(text_of(sweep.at("design"))), num(find(sweep, "repetitions")), xml_escape(sweep.value("seeds", "")),
                   num(find(sweep, "seed")));
  s += "<table>\n<tr><th class=\"l\">axis</th><th class=\"l\">values</th></tr>\n";
  for (const auto& a : sweep.at("axes"))
    s += fmt::format("<tr><td class=\"l\"><code>{}</code></td><td class=\"l\">{}</td></tr>\n", xml_escape(a.at("key").get<std::string>()),
                     xml_escape(a.at("values").is_null() ? "range " + a.at("range").dump() : a.at("values").dump()));
  s += "</table>\n";
  html += section("summary", "Summary", s);

  // Coverage of the stated intervals.
  const json& cov = sweep.at("coverage");
  if (!cov.empty()) {
    std::string c = "<table>\n<tr><th class=\"l\">stated interval</th><th>runs</th><th>truth inside</th><th>nominal</th><th class=\"l\">verdict</th></tr>\n";
    for (const auto& item : cov.items()) {
      const json& v = item.value();
      if (!v.contains("wilson95")) continue;  // a yes/no statement per run
      c += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{} ({:.1f} %; 95 % Wilson interval {:.1f}&ndash;{:.1f} % for {} independent trials: {})</td><td>95 %</td><td class=\"l\">{}</td></tr>\n",
                       xml_escape(v.at("statement").get<std::string>()), num(find(v, "runs")), num(find(v, "inside")),
                       100 * v.at("coverage").get<double>(), 100 * v.at("wilson95")[0].get<double>(), 100 * v.at("wilson95")[1].get<double>(),
                       num(find(v, "independent_trials")), xml_escape(v.value("trials_note", "")),
                       v.at("consistent").get<bool>() ? "consistent with 95 %"
                       : v.at("coverage").get<double>() < 0.95 ? "the stated uncertainty is too small"
                                                              : "the stated uncertainty is too large");
    }
    for (const char* k : {"m3c2_internal", "m3c2_external", "m3c2_ep"})
      if (cov.contains(k)) {
        const json& v = cov.at(k);
        c += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{:.1f} % of the core points (mean over runs; {:.1f}&ndash;{:.1f} %)</td><td>95 %</td><td class=\"l\"></td></tr>\n",
                         xml_escape(v.at("statement").get<std::string>()), num(find(v, "runs")), 100 * v.at("coverage").at("mean").get<double>(),
                         100 * v.at("coverage").at("min").get<double>(), 100 * v.at("coverage").at("max").get<double>());
      }
    c += "</table>\n<p class=\"note\">How often the truth fell inside each 95 % interval the estimators state, over the Monte Carlo runs: "
         "a statement users can rely on covers the truth 95 % of the time.</p>\n";
    html += section("coverage", "Coverage of the stated uncertainty", c);
  }

  // Error budget.
  const json& budget = sweep.at("budget");
  if (!budget.empty()) {
    std::string b;
    bool on = false;
    for (const auto& [metric, v] : budget.items()) {
      on = v.value("mode", "off") == "on";
      b += fmt::format("<h3><code>{}</code></h3>\n<table>\n<tr><th class=\"l\">source</th><th>RMS with it {}</th><th>mean square it adds</th><th>share</th></tr>\n",
                       xml_escape(metric), on ? "alone on" : "off");
      const std::string none_row = fmt::format("<tr><td class=\"l\">every source off ({})</td><td>{}</td><td></td><td>{:.1f} %</td></tr>\n",
                                               on ? "the base" : "what is left", num(find(v, "rms_none")), 100 * v.at("share_none").get<double>());
      if (on) b += none_row;
      else b += fmt::format("<tr><td class=\"l\">all sources on</td><td>{}</td><td></td><td>100 %</td></tr>\n", num(find(v, "rms_all")));
      for (const auto& src : v.at("sources"))
        b += fmt::format("<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td>{:.1f} %</td></tr>\n", xml_escape(src.at("name").get<std::string>()),
                         num(find(src, on ? "rms_alone" : "rms_without")), num(find(src, "mean_square_contribution")), 100 * src.at("share").get<double>());
      if (on) b += fmt::format("<tr><td class=\"l\">all sources on</td><td>{}</td><td></td><td>100 %</td></tr>\n", num(find(v, "rms_all")));
      else b += none_row;
      b += "</table>\n" + budget_chart(metric, v);
    }
    b += on ? "<p class=\"note\">Mean squares over the repetitions: a source's share is what the mean square gains when that source "
              "alone is switched on over the base (every source off), as a share of the mean square with all of them on. Shares need not add "
              "to 100 %: sources interact, and each share has the Monte Carlo noise of its repetitions.</p>\n"
            : "<p class=\"note\">Mean squares over the repetitions at the first configuration: a source's share is what the mean square loses "
              "when that source alone is switched off. Shares need not add to 100 %: sources interact, and each share has the Monte Carlo "
              "noise of its repetitions.</p>\n";
    html += section("budget", "Error budget", b);
  }

  // Charts: every metric against every axis with more than one value.
  std::vector<std::string> axes;
  for (const auto& a : sweep.at("axes"))
    if (axis_values(sweep, a.at("key").get<std::string>()).size() > 1) axes.push_back(a.at("key").get<std::string>());
  std::string charts;
  for (const auto& m : sweep.at("metrics")) {
    const std::string metric = m.get<std::string>();
    for (const auto& axis : axes) {
      std::string series;
      for (const auto& other : axes)
        if (other != axis) {
          series = other;
          break;
        }
      charts += metric_chart(sweep, metric, axis, series);
    }
  }
  if (!charts.empty()) html += section("charts", "Metrics against the axes", charts);

  // Configurations: mean +- sd of each metric.
  std::string t = "<table>\n<tr><th>#</th>";
  for (const auto& a : sweep.at("axes")) t += "<th class=\"l\"><code>" + xml_escape(a.at("key").get<std::string>()) + "</code></th>";
  t += "<th>runs ok</th>";
  for (const auto& m : sweep.at("metrics")) t += "<th><code>" + xml_escape(m.get<std::string>()) + "</code></th>";
  t += "</tr>\n";
  for (const auto& c : sweep.at("configurations")) {
    t += fmt::format("<tr><td>{}</td>", num(find(c, "configuration")));
    for (const auto& a : sweep.at("axes")) {
      const std::string k = a.at("key").get<std::string>();
      t += "<td class=\"l\">" + (c.at("values").contains(k) ? xml_escape(text_of(c.at("values").at(k))) : "") + "</td>";
    }
    t += fmt::format("<td>{} / {}</td>", num(find(c, "ok")), num(find(c, "runs")));
    for (const auto& m : sweep.at("metrics")) {
      const json& st = c.at("metrics").at(m.get<std::string>());
      t += st.value("n", 0) == 0 ? "<td>&ndash;</td>" : "<td>" + num(find(st, "mean")) + (st.at("sd").is_null() ? "" : " &plusmn; " + num(find(st, "sd"), 3)) + "</td>";
    }
    t += "</tr>\n";
  }
  t += "</table>\n<p class=\"note\">Mean &plusmn; sample standard deviation over the repetitions; every run is in runs.csv.</p>\n";
  html += section("configurations", "Configurations", t);

  std::string f;
  for (const auto& r : sweep.at("runs"))
    if (r.at("status") == "failed")
      f += fmt::format("<tr><td class=\"l\">{}</td><td class=\"l\">{}</td></tr>\n", xml_escape(r.at("id").get<std::string>()), xml_escape(r.value("error", "")));
  if (!f.empty()) html += section("failures", "Failed runs", "<table>\n<tr><th class=\"l\">run</th><th class=\"l\">error</th></tr>\n" + f + "</table>\n");
  html += section("config", "Sweep file as read", "<pre>" + xml_escape(sweep.at("config").dump(2)) + "</pre>\n");
  html += "</body>\n</html>\n";
  write_text_atomically(path, html);
}

}  // namespace pitlab::reports
