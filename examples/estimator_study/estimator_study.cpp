// The estimator study: every estimator of TMIN_RSA (per-call, sampled:K, batch, difference) and
// the cost model of T_IT, run through the experiment protocol on a workload whose true costs are
// known (workload.hpp), in regimes chosen to make estimators fail. Per estimator and regime:
// overhead (extra time of the estimate's runs over the bare replay), error against the truth,
// spread over repeats, and the flags and undefined figures the toolkit gave.
//
//   estimator_study [--repeats R] [--quick] [--json FILE] [--markdown FILE]

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "common/options.hpp"
#include "workload.hpp"

namespace {

using rayprobe::figure;
using rayprobe::study::workload;

struct regime {
  workload w;
  std::string why;  // what the regime tests
};

std::vector<regime> regimes(bool quick) {
  const std::uint32_t q = quick ? 20000 : 200000;
  std::vector<regime> r;
  workload b;
  b.queries = q;
  r.push_back({b, "tests (40 iterations) about as dear as the application's work per query"});
  workload cheap = b;
  cheap.name = "cheap-tests";
  cheap.test = 2;
  cheap.fail = 2;
  r.push_back({cheap, "a test (2 iterations) cheaper than a pair of timer reads"});
  workload tapp = b;
  tapp.name = "tapp-dominant";
  tapp.queries = q / 20;
  tapp.app = 4000;
  r.push_back({tapp, "TAPP / TMIN_RSA = 200: the application's time dwarfs the tests"});
  workload few = b;
  few.name = "few-queries";
  few.queries = 300;
  r.push_back({few, "300 queries, about 150 tests: few samples, runs of tens of microseconds"});
  workload none = b;
  none.name = "no-hits";
  none.hit_rate = 0;
  r.push_back({none, "no query hits: TMIN_RSA = 0, rITM and YRUN undefined"});
  workload noisy = b;
  noisy.name = "noise";
  noisy.noise = true;
  r.push_back({noisy, "a competing busy thread on the same core"});
  return r;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double cv(const std::vector<double>& v) {
  return figure::of_samples(v).has_value() ? figure::of_samples(v).spread_of().cv : std::nan("");
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      o += '\\', o += c;
    else if (static_cast<unsigned char>(c) < 0x20)
      o += ' ';
    else
      o += c;
  }
  return o + "\"";
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string pct(double v, int digits = 1) {
  if (!std::isfinite(v)) return "undef";
  char b[40];
  std::snprintf(b, sizeof b, "%+.*f", digits, v);
  return b;
}

std::string plain(double v, int digits = 1) {
  if (!std::isfinite(v)) return "undef";
  char b[40];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// The flags and undefined figures of a row, as short text.
std::string flags_of(const rayprobe::minimum_test_output& r) {
  std::string s;
  auto add = [&](const char* name, const figure& f) {
    if (!f.has_value())
      s += std::string(s.empty() ? "" : "; ") + name + " undef (" + f.reason() + ")";
    else if (f.flagged())
      s += std::string(s.empty() ? "" : "; ") + name + " ! (" + f.flag() + ")";
  };
  add("TMIN_RSA", r.TMIN_RSA);
  add("TAPP", r.TAPP);
  add("YRUN", r.YRUN);
  add("YRAT", r.YRAT);
  add("rITM", r.rITM);
  return s;
}

std::string short_flags(const rayprobe::minimum_test_output& r) {
  std::string s;
  auto add = [&](const char* name, const figure& f) {
    if (!f.has_value())
      s += std::string(s.empty() ? "" : ", ") + name + " undef";
    else if (f.flagged())
      s += std::string(s.empty() ? "" : ", ") + name + " !";
  };
  add("TMIN_RSA", r.TMIN_RSA);
  add("TAPP", r.TAPP);
  add("YRUN", r.YRUN);
  add("YRAT", r.YRAT);
  add("rITM", r.rITM);
  return s.empty() ? "-" : s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app(
      "The estimator study: every estimator of TMIN_RSA (per-call, sampled:K, batch, difference)\n"
      "and the cost model of T_IT, run through the experiment protocol on a workload whose true\n"
      "costs are known, in regimes chosen to make estimators fail. Per estimator and regime:\n"
      "overhead (extra time of the estimate's runs over the bare replay), error against the\n"
      "truth, spread over repeats, and the flags and undefined figures the toolkit gave.\n",
      "estimator_study");
  int repeats = 7;
  bool quick = false;
  std::string json_path, md_path;
  rayprobe::options::add_repeats(app, repeats, "repeats of each estimate", 2, 100);
  app.add_flag("--quick", quick, "the regimes with a tenth of the queries");
  app.add_option("--json", json_path,
                 "also write the results as JSON (for scripts/charts.py --study)")
      ->type_name("FILE");
  app.add_option("--markdown", md_path, "also write the table as Markdown")->type_name("FILE");
  rayprobe::options::parse(app, argc, argv);

  const std::vector<std::string> estimators{"per-call",        "sampled:4", "sampled:16",
                                            "sampled:64",      "batch",     "difference",
                                            "per-call:fenced", "batch:cpu", "difference:cpu"};
  const double spt = rayprobe::cycle_clock::seconds_per_tick();
  const double pair = rayprobe::study::pair_overhead_ticks() * spt;
  const double iter = rayprobe::study::calibrate(1000, 20000) / 1000;
  std::ostringstream js, md;
  js << "{\n  \"title\": \"estimator study\",\n  \"clock\": "
     << json_string(rayprobe::cycle_clock::name())
     << ",\n  \"timer_pair_seconds\": " << json_number(pair)
     << ",\n  \"spin_iteration_seconds\": " << json_number(iter) << ",\n  \"repeats\": " << repeats
     << ",\n  \"regimes\": [\n";
  md << "| regime | estimator | overhead % | TMIN_RSA error % | spread % | T_IT error % | YRUN "
        "(true) | "
        "flags and undefined figures |\n|---|---|---:|---:|---:|---:|---|---|\n";
  std::fprintf(stderr,
               "estimator_study: timer read pair %.1f ns, spin iteration %.3f ns, %d repeats\n",
               pair * 1e9, iter * 1e9, repeats);
  const auto rs = regimes(quick);
  for (std::size_t ri = 0; ri < rs.size(); ++ri) {
    const workload& w = rs[ri].w;
    const rayprobe::study::truth t = rayprobe::study::true_costs(w);
    js << "    {\"name\": " << json_string(w.name) << ", \"why\": " << json_string(rs[ri].why)
       << ", \"queries\": " << w.queries << ", \"hit_rate\": " << json_number(w.hit_rate)
       << ", \"app_iterations\": " << w.app << ", \"test_iterations\": " << w.test
       << ", \"fail_iterations\": " << w.fail << ", \"noise\": " << (w.noise ? "true" : "false")
       << ",\n     \"truth\": {\"TMIN_RSA\": " << json_number(t.TMIN_RSA)
       << ", \"T_IT\": " << json_number(t.T_IT) << ", \"C_succ\": " << json_number(t.c_succ)
       << ", \"C_fail\": " << json_number(t.c_fail) << ", \"hits\": " << t.hits
       << "},\n     \"estimators\": [\n";
    std::fprintf(stderr, "[%zu/%zu] %s: C_succ %.2f ns, TMIN_RSA %.3g s\n", ri + 1, rs.size(),
                 w.name.c_str(), t.c_succ * 1e9, t.TMIN_RSA);
    for (std::size_t ei = 0; ei < estimators.size(); ++ei) {
      const auto res = rayprobe::study::run(w, estimators[ei], repeats);
      const auto& r = res.row;
      const double bare = median(res.costs.bare);
      std::vector<double> extra_rel;
      for (std::size_t k = 0; k < res.costs.extra.size(); ++k)
        extra_rel.push_back(res.costs.extra[k] / res.costs.bare[k]);
      const double overhead = 100 * median(extra_rel);
      const double tmin = r.TMIN_RSA.value();
      const double err = t.TMIN_RSA > 0 ? 100 * (tmin - t.TMIN_RSA) / t.TMIN_RSA : std::nan("");
      const double spread =
          r.TMIN_RSA.has_spread() ? 100 * r.TMIN_RSA.spread_of().cv : std::nan("");
      const double tit = median(res.costs.T_IT);
      const double tit_err =
          t.T_IT > 0 && std::isfinite(tit) ? 100 * (tit - t.T_IT) / t.T_IT : std::nan("");
      const double tapp_true = bare - t.TMIN_RSA;
      const double yrun_true =
          t.TMIN_RSA > 0 ? (median(res.costs.TR) - tapp_true) / t.TMIN_RSA : std::nan("");
      const double yrun = r.YRUN.value();
      const double yrun_err = std::isfinite(yrun) && std::isfinite(yrun_true)
                                  ? 100 * (yrun - yrun_true) / yrun_true
                                  : std::nan("");
      js << "       {\"estimator\": " << json_string(estimators[ei])
         << ", \"overhead_pct\": " << json_number(overhead)
         << ", \"TMIN_RSA\": " << json_number(tmin)
         << ", \"TMIN_RSA_error_pct\": " << json_number(err)
         << ", \"TMIN_RSA_spread_pct\": " << json_number(spread)
         << ", \"T_IT\": " << json_number(tit) << ", \"T_IT_error_pct\": " << json_number(tit_err)
         << ", \"T_IT_spread_pct\": " << json_number(100 * cv(res.costs.T_IT))
         << ", \"TAPP\": " << json_number(r.TAPP.value())
         << ", \"TAPP_true\": " << json_number(tapp_true) << ", \"YRUN\": " << json_number(yrun)
         << ", \"YRUN_true\": " << json_number(yrun_true)
         << ", \"YRUN_error_pct\": " << json_number(yrun_err)
         << ", \"bare_seconds\": " << json_number(bare)
         << ", \"flags\": " << json_string(flags_of(r)) << "}"
         << (ei + 1 < estimators.size() ? "," : "") << "\n";
      md << "| " << w.name << " | " << estimators[ei] << " | " << plain(overhead) << " | "
         << (std::isfinite(err) ? pct(err)
                                : "undef (TMIN_RSA " + plain(tmin * 1e6, 2) + " µs, truth 0)")
         << " | " << plain(spread) << " | " << pct(tit_err) << " | "
         << (std::isfinite(yrun) ? plain(yrun, 2) : "undef") << " (" << plain(yrun_true, 2)
         << ") | " << short_flags(r) << " |\n";
      std::fprintf(stderr,
                   "  %-11s overhead %7.1f%%  TMIN_RSA error %s%%  spread %s%%  T_IT error %s%%\n",
                   estimators[ei].c_str(), overhead, pct(err).c_str(), plain(spread).c_str(),
                   pct(tit_err).c_str());
    }
    js << "     ]}" << (ri + 1 < rs.size() ? "," : "") << "\n";
  }
  js << "  ]\n}\n";
  std::cout << md.str();
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    f << js.str();
    if (!f) {
      std::cerr << "estimator_study: cannot write " << json_path << "\n";
      return 1;
    }
  }
  if (!md_path.empty()) {
    std::ofstream f(md_path);
    f << md.str();
    if (!f) {
      std::cerr << "estimator_study: cannot write " << md_path << "\n";
      return 1;
    }
  }
  return 0;
}
