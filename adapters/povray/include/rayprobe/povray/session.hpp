#pragma once
/// \file povray/session.hpp
/// What is POV-Ray's in measuring a POV-Ray-style tracer, around the core's probe and process
/// run (probe.hpp, process.hpp): the id table of the top-level objects, the one render thread
/// that record and replay need, and the render window — from the end of the structure's build
/// (begin) to the end of the render (render_done) — with the report written when the image is.
///
/// A POV-Ray-style tracer keeps a flat list of top-level objects, each with its own intersection
/// routine; a bounding hierarchy (a slab/box tree walked with a priority queue, or a BSP tree) is
/// built over that list once before rendering. An object's id is its index in that list after
/// the build: the same in every process of a measurement. Queries outside the render window (a
/// parser's trace(), a bounding test inside an object test) are not the scene's queries.
///
/// The phase comes from the environment `rayprobe measure` sets (process.hpp); RAYPROBE_POV_SCENE
/// names the scene in the row and the recording. A tracer can also drive the probe itself
/// (probe()), e.g. for a counted run in its own process.

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "rayprobe/method/process.hpp"
#include "rayprobe/probe/census.hpp"
#include "rayprobe/probe/clock.hpp"
#include "rayprobe/probe/error.hpp"
#include "rayprobe/probe/hash.hpp"
#include "rayprobe/probe/probe.hpp"
#include "rayprobe/probe/recording.hpp"

namespace rayprobe::povray {

/// What one replayed test needs: the query site's single test of an object (type-erased, valid
/// while the site's query is open) and the query's fingerprint.
struct query {
  const void* site = nullptr;
  bool (*test)(const void* site, std::int32_t id) = nullptr;
  std::uint32_t fingerprint = 0;
};
/// The probe's view of a hit: the id of the top-level object whose accepted test was closest
/// (the site's own hit record holds the rest).
struct answer {
  std::int32_t id = no_id;
};

namespace detail {
struct object_of {
  std::int32_t operator()(const answer& a) const { return a.id; }
};
struct test_of {
  bool operator()(std::int32_t id, const query& q, answer&) const { return q.test(q.site, id); }
};
struct fingerprint_of {
  std::uint32_t operator()(const query& q) const { return q.fingerprint; }
};
}  // namespace detail

/// The probe of a POV-Ray-style tracer: one per process.
using probe_type =
    rayprobe::probe<query, answer, detail::object_of, detail::test_of, detail::fingerprint_of>;

/// The process-wide session (see the file comment).
class session {
 public:
  /// The session, its process run set up from the environment on first use.
  static session& instance() {
    static session* s = new session;  // never destroyed: hooks may run during static destruction
    return *s;
  }

  /// The probe at the tracer's query sites.
  probe_type& probe() { return probe_; }
  /// This process's run of `rayprobe measure` (inert when not under it).
  process_run<probe_type>& run() { return run_; }

  /// Names the row and the recording: scene, testing procedure, the RSA's prefix (the RSA is
  /// "<prefix>-<structure>"). Call before the build.
  void configure(std::string scene, std::string tp, std::string rsa_prefix) {
    scene_ = std::move(scene);
    tp_ = std::move(tp);
    prefix_ = std::move(rsa_prefix);
  }

  /// The structure over `objects` was built in `seconds` (process CPU) with census `c` (none:
  /// no structure): every top-level object gets its index as id, and the render window opens.
  template <class Object>
  void built(const std::vector<Object*>& objects, const std::string& structure, double seconds,
             const census& c) {
    table_.assign(objects.begin(), objects.end());
    ids_.clear();
    for (std::size_t i = 0; i < table_.size(); ++i)
      ids_.emplace(table_[i], static_cast<std::int32_t>(i));
    structure_ = structure;
    census_ = c;
    owner_ = std::thread::id{};
    run_.set_build_seconds(seconds);
    run_.set_census(c);
    run_.set_objects(table_.size());
    run_.set_names(scene_, rsa());
    run_.set_info(info());
    run_.set_retimable(
        false);  // a query's test is the site's own, valid only while the site is open
    run_.begin();
  }
  /// The render has ended (first call only): TR.
  void render_done() { run_.end(); }
  /// Writes the run's report with the output's hash (once); see process_run::finish.
  bool finish(std::uint64_t output_hash) {
    run_.end();
    run_.set_output_hash(output_hash);
    return run_.finish();
  }
  /// Hashes the pixels of the image file at `path` (a PPM's header, which may carry the render's
  /// date, left out; other formats whole) and finishes (finish()).
  bool finish_with_image(const std::string& path) { return finish(image_hash(path)); }

  /// Whether the probe's queries are live now (a phase of a run is open).
  bool live() const { return probe_.phase() != probe_phase::off; }
  /// Keeps an error for the report and stops counting.
  void fail(const std::string& what) {
    std::lock_guard<std::mutex> lock(m_);
    run_.fail(what);
  }

  /// The id of a top-level object, or no_id for a pointer that is not one.
  std::int32_t id_of(const void* o) const {
    auto it = ids_.find(o);
    return it == ids_.end() ? no_id : it->second;
  }
  /// The object of an id, or nullptr for no_id or an id out of range.
  const void* object_at(std::int32_t id) const {
    return id >= 0 && static_cast<std::size_t>(id) < table_.size()
               ? table_[static_cast<std::size_t>(id)]
               : nullptr;
  }
  /// The census of the last build.
  const census& census_of() const { return census_; }
  /// Number of top-level objects (N).
  std::size_t objects() const { return table_.size(); }
  /// The row's RSA name: "<prefix>-<structure>".
  std::string rsa() const { return prefix_ + "-" + structure_; }

  /// Whether this thread may issue the probe's queries: the first thread that does is the render
  /// thread; another one is an error (the order of one thread's queries is the only deterministic
  /// one: record and replay need one render thread, POV-Ray's +WT1).
  bool render_thread() {
    const std::thread::id me = std::this_thread::get_id();
    if (RAYPROBE_LIKELY(me == owner_)) return true;
    std::lock_guard<std::mutex> lock(m_);
    if (owner_ == std::thread::id{}) {
      owner_ = me;
      return true;
    }
    if (me == owner_) return true;
    run_.fail(
        "queries from more than one render thread: record and replay need one (POV-Ray: +WT1)");
    return false;
  }

  /// What a recording of this session belongs to.
  recording_info info() const {
    recording_info i;
    i.scene = scene_;
    i.scene_fingerprint = table_.size();
    i.tp = tp_ + " " + rsa();
    return i;
  }

  /// FNV-1a of an image file's pixels: after the header of a binary PPM/PGM (comments in it
  /// skipped), the whole file otherwise; 0 when it cannot be read.
  static std::uint64_t image_hash(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return 0;
    const std::string b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::size_t i = 0;
    if (b.size() > 2 && b[0] == 'P' && (b[1] == '5' || b[1] == '6')) {
      i = 2;
      for (int fields = 0; fields < 3 && i < b.size();) {
        while (i < b.size() && (b[i] == ' ' || b[i] == '\t' || b[i] == '\r' || b[i] == '\n')) ++i;
        if (i < b.size() && b[i] == '#') {
          while (i < b.size() && b[i] != '\n') ++i;
          continue;
        }
        while (i < b.size() && !(b[i] == ' ' || b[i] == '\t' || b[i] == '\r' || b[i] == '\n')) ++i;
        ++fields;
      }
      ++i;  // the one whitespace after maxval
    }
    return rayprobe::hash::fnv1a64(i < b.size() ? b.data() + i : nullptr,
                                   i < b.size() ? b.size() - i : 0);
  }

 private:
  session() : probe_({}, {}, {}), run_(probe_, {}) {
    if (const char* s = std::getenv("RAYPROBE_POV_SCENE")) scene_ = s;
  }

  probe_type probe_;
  process_run<probe_type> run_;
  std::mutex m_;
  std::string scene_ = "scene", tp_ = "povray", prefix_ = "povray", structure_ = "none";
  census census_;
  std::vector<const void*> table_;
  std::unordered_map<const void*, std::int32_t> ids_;
  std::thread::id owner_{};
};

}  // namespace rayprobe::povray
