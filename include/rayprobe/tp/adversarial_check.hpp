#pragma once
/// \file tp/adversarial_check.hpp
/// The check of any number of RSAs (as shooters) against the naive oracle on adversarial
/// queries, closest-hit and any-hit, every answer sorted into agreement, tie, invalid or
/// disagreement (the rules: docs/adversarial.md).

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "../probe/error.hpp"
#include "../probe/timer.hpp"
#include "../rsa/naive.hpp"
#include "../rsa/shooter.hpp"
#include "../scene/prepared.hpp"
#include "adversarial_generator.hpp"
#include "detail/adversarial_judge.hpp"
#include "progress.hpp"
#include "work_units.hpp"

namespace rayprobe::tp {

/// The reference RSA settings the adversarial check covers by default: every grid rule,
/// mailboxes and overlap test, the kd-tree by default and without its mailbox or clipping,
/// the BVH by default (4-wide, float box tests), binary and with its smallest leaves.
inline std::vector<std::string> adversarial_reference_specs() {
  return {"grid",
          "grid:rule=regular,mailbox=1",
          "grid:rule=klimaszewski,overlap=box",
          "kdtree",
          "kdtree:mb=0,clip=box",
          "bvh",
          "bvh:width=2",
          "bvh:leaf=1,bins=4"};
}

/// An RSA to check: its name, a shooter, and its tolerance factor tol (see the file comment).
struct adversarial_rsa {
  std::string name;
  std::shared_ptr<const rsa::shooter> shooter;
  double tolerance = 1e-9;
  /// The queries the RSA can be asked (empty: all). A query it cannot is not asked: a rejection
  /// when the query is invalid, a disagreement ("refused") when it is valid. For an RSA that
  /// would crash on some valid rays, e.g. one whose foreign library asserts on their range.
  std::function<bool(const scene::ray&)> accepts;
};

/// Counts of outcomes over a set of queries.
struct adversarial_tally {
  std::uint64_t queries = 0;        ///< queries asked (each both closest-hit and any-hit)
  std::uint64_t agreements = 0;     ///< both answers agree with naive
  std::uint64_t ties = 0;           ///< a tie in at least one answer, no disagreement
  std::uint64_t invalid = 0;        ///< invalid queries answered "no hit" or rejected throughout
  std::uint64_t disagreements = 0;  ///< a disagreement in at least one answer
  std::uint64_t closest_ties = 0, closest_disagreements = 0;  ///< of the closest-hit answers
  std::uint64_t any_ties = 0, any_disagreements = 0;          ///< of the any-hit answers
  std::uint64_t rejected = 0;    ///< invalid queries the RSA threw an error for or refused
  std::uint64_t refused = 0;     ///< valid queries not asked (adversarial_rsa::accepts)
  std::uint64_t naive_hits = 0;  ///< queries naive finds a hit for

  /// Adds another tally.
  void add(const adversarial_tally& o) {
    queries += o.queries;
    agreements += o.agreements;
    ties += o.ties;
    invalid += o.invalid;
    disagreements += o.disagreements;
    closest_ties += o.closest_ties;
    closest_disagreements += o.closest_disagreements;
    any_ties += o.any_ties;
    any_disagreements += o.any_disagreements;
    rejected += o.rejected;
    refused += o.refused;
    naive_hits += o.naive_hits;
  }
};

/// A query that did not agree, described (hex floats, so it can be replayed exactly).
struct adversarial_example {
  std::uint64_t index = 0;  ///< query number
  adversarial_class cls = adversarial_class::axis;
  bool disagreement = true;  ///< false: a tie
  std::string text;
};

/// The outcome for one RSA: totals, per class, and the first few disagreements and ties.
struct adversarial_rsa_result {
  std::string name;
  double tolerance = 0;
  adversarial_tally total;
  std::array<adversarial_tally, adversarial_class_count> by_class{};
  std::vector<adversarial_example> examples;  ///< in query order, disagreements first
};

/// The outcome of check_adversarial on one scene.
struct adversarial_report {
  std::string scene;
  std::size_t objects = 0;
  std::uint64_t seed = 0;
  std::uint64_t queries = 0;
  double seconds = 0;  ///< wall time of the check
  std::vector<adversarial_class> classes;
  std::vector<adversarial_rsa_result> rsas;
};

/// Settings of check_adversarial.
struct adversarial_settings {
  std::uint64_t count = 10000;  ///< queries
  unsigned threads = 1;         ///< worker threads; 0: the hardware's count
  std::size_t examples = 5;     ///< disagreements (and, as many, ties) kept per RSA
  progress_fn progress;         ///< told of each finished unit of 1024 queries
};

namespace detail {

/// One RSA's answers to one query, judged: the tally of their outcomes and, unless they agree,
/// what differed.
struct adv_answer {
  adversarial_tally tally;
  std::string what;
};

/// Asks RSA `a` the query `r` (closest-hit, then any-hit) and judges its answers against
/// naive's; `bad`: the query is invalid (invalid_query).
inline adv_answer ask_and_judge(adv_judge& judge, const adversarial_rsa& a, const scene::ray& r,
                                bool bad, const rayprobe::query_key& key) {
  adversarial_tally t;
  t.queries = 1;
  t.naive_hits = judge.want().found();
  rsa::closest_hit got;
  std::uint32_t got_any = rsa::no_object;
  std::string error;
  bool threw = false;
  const bool refused = a.accepts && !a.accepts(r);
  try {
    if (refused)
      RAYPROBE_THROW(usage_error("rayprobe.adversarial", "refused: outside the RSA's range"));
    got = a.shooter->closest(r, query_kind::other, key);
    got_any = a.shooter->occluded(r, query_kind::shadow, key);
  } catch (const rayprobe::error& e) {
    threw = true;
    error = e.what();
  } catch (const std::exception& e) {
    threw = true;
    error = std::string("not a rayprobe::error: ") + e.what();
  }
  std::string what;
  if (bad) {
    const bool rejected = threw && error.rfind("not a rayprobe::error", 0) != 0;
    if ((!threw && !got.found() && got_any == rsa::no_object && !judge.want().found()) ||
        (rejected && !judge.want().found())) {
      t.invalid = 1;
      t.rejected = rejected;
    } else {
      t.disagreements = 1;
      t.closest_disagreements = got.found() || threw || judge.want().found();
      t.any_disagreements = got_any != rsa::no_object || threw;
      what = threw
                 ? "invalid query: threw " + error
                 : "invalid query: naive " + detail::describe_hit(judge.want()) + ", got " +
                       detail::describe_hit(got) + ", occluder " +
                       (got_any == rsa::no_object ? std::string("none") : std::to_string(got_any));
    }
  } else if (threw) {
    t.disagreements = t.closest_disagreements = t.any_disagreements = 1;
    t.refused = refused;
    what = "threw " + error;
  } else {
    const detail::adv_outcome oc = judge.closest(got, a.tolerance);
    const detail::adv_outcome oa =
        judge.any(got_any, a.tolerance, got, oc == detail::adv_outcome::tie);
    t.closest_ties = oc == detail::adv_outcome::tie;
    t.closest_disagreements = oc == detail::adv_outcome::disagree;
    t.any_ties = oa == detail::adv_outcome::tie;
    t.any_disagreements = oa == detail::adv_outcome::disagree;
    if (t.closest_disagreements || t.any_disagreements)
      t.disagreements = 1;
    else if (t.closest_ties || t.any_ties)
      t.ties = 1;
    else
      t.agreements = 1;
    if (!t.agreements)
      what = "closest: naive " + detail::describe_hit(judge.want()) + ", got " +
             detail::describe_hit(got) + "; any-hit: naive " +
             (judge.want().found() ? "occluded" : "none") + ", got " +
             (got_any == rsa::no_object ? std::string("none") : std::to_string(got_any));
  }
  return {t, what};
}

/// A report for `rsas` over `gen`'s scene with nothing counted yet.
inline adversarial_report empty_report(const adversarial_generator& gen,
                                       const std::vector<adversarial_rsa>& rsas,
                                       const adversarial_settings& st, std::size_t objects,
                                       const std::string& scene_name) {
  adversarial_report rep;
  rep.scene = scene_name;
  rep.objects = objects;
  rep.seed = gen.seed();
  rep.queries = st.count;
  rep.classes = gen.classes();
  rep.rsas.resize(rsas.size());
  for (std::size_t i = 0; i < rsas.size(); ++i) {
    rep.rsas[i].name = rsas[i].name;
    rep.rsas[i].tolerance = rsas[i].tolerance;
  }
  return rep;
}

/// Keeps the first st.examples disagreements and as many ties of each RSA by query number,
/// whatever order the threads found them in.
inline void keep_first_examples(adversarial_report& rep, std::size_t examples) {
  for (adversarial_rsa_result& res : rep.rsas) {
    std::sort(res.examples.begin(), res.examples.end(),
              [](const adversarial_example& a, const adversarial_example& b) {
                if (a.disagreement != b.disagreement) return a.disagreement;
                return a.index < b.index;
              });
    std::vector<adversarial_example> kept;
    std::size_t dis = 0, ties = 0;
    for (adversarial_example& e : res.examples)
      if (e.disagreement ? dis++ < examples : ties++ < examples) kept.push_back(std::move(e));
    res.examples = std::move(kept);
  }
}

}  // namespace detail

/// Asks every RSA of `rsas` the first st.count queries of `gen` (closest-hit and any-hit each)
/// and compares each answer with the naive RSA over `s` (see the file comment for the outcomes).
/// Exceptions of an RSA on a valid query count as disagreements; counts do not depend on the
/// thread count.
inline adversarial_report check_adversarial(const scene::prepared_scene& s,
                                            const adversarial_generator& gen,
                                            const std::vector<adversarial_rsa>& rsas,
                                            const adversarial_settings& st = {},
                                            const std::string& scene_name = "") {
  for (const adversarial_rsa& a : rsas)
    if (!a.shooter)
      RAYPROBE_THROW(usage_error("rayprobe.adversarial", "'" + a.name + "': no shooter given"));
  if (gen.shapes().size() != s.size())
    RAYPROBE_THROW(usage_error("rayprobe.adversarial",
                               "the generator's scene has " + std::to_string(gen.shapes().size()) +
                                   " objects, the prepared scene " + std::to_string(s.size())));
  auto keep = std::shared_ptr<const scene::prepared_scene>(&s, [](const scene::prepared_scene*) {});
  const rsa::naive oracle(keep);
  const double diagonal = s.scene_bounds().diagonal() > 0 ? s.scene_bounds().diagonal() : 1.0;

  adversarial_report rep = detail::empty_report(gen, rsas, st, s.size(), scene_name);
  constexpr std::uint64_t unit = 1024;
  const std::uint64_t units = (st.count + unit - 1) / unit;
  std::mutex m;
  rayprobe::stopwatch<> w;
  run_units(
      units, st.threads, st.progress, [&](std::size_t u, const std::atomic<bool>& stop) {
        std::vector<adversarial_rsa_result> local(rsas.size());
        std::vector<std::size_t> dis_kept(rsas.size(), 0), ties_kept(rsas.size(), 0);
        const std::uint64_t first = u * unit, last = std::min(st.count, first + unit);
        const rayprobe::query_key key{static_cast<std::uint32_t>(u), 0};
        for (std::uint64_t i = first; i < last && !stop.load(std::memory_order_relaxed); ++i) {
          const adversarial_query q = gen.query(i);
          const scene::ray& r = q.ray;
          const bool bad = invalid_query(r);
          detail::adv_judge judge(s, oracle, r, diagonal, &gen.shapes());
          const auto ci = static_cast<std::size_t>(q.cls);
          for (std::size_t k = 0; k < rsas.size(); ++k) {
            const detail::adv_answer ans = detail::ask_and_judge(judge, rsas[k], r, bad, key);
            const adversarial_tally& t = ans.tally;
            const std::string& what = ans.what;
            adversarial_rsa_result& res = local[k];
            res.total.add(t);
            res.by_class[ci].add(t);
            std::size_t& kept = t.disagreements ? dis_kept[k] : ties_kept[k];
            if ((t.disagreements || t.ties) && kept++ < st.examples)
              res.examples.push_back({i, q.cls, t.disagreements != 0,
                                      std::string(name(q.cls)) + " query " + std::to_string(i) +
                                          ": " + what + " for " + detail::describe_ray(r)});
          }
        }
        std::lock_guard<std::mutex> lock(m);
        for (std::size_t k = 0; k < rsas.size(); ++k) {
          rep.rsas[k].total.add(local[k].total);
          for (std::size_t c = 0; c < adversarial_class_count; ++c)
            rep.rsas[k].by_class[c].add(local[k].by_class[c]);
          rep.rsas[k].examples.insert(rep.rsas[k].examples.end(), local[k].examples.begin(),
                                      local[k].examples.end());
        }
      });
  rep.seconds = w.seconds();
  detail::keep_first_examples(rep, st.examples);
  return rep;
}

}  // namespace rayprobe::tp
