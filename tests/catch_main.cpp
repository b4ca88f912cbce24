// The main function of rayprobe's Catch2 programs. Under ctest it also checks that a test case
// that starts a thread has the ctest label "threads", which the ThreadSanitizer stage of
// scripts/test.sh runs: tests/rayprobe_tests.cmake gives the label to the test cases tagged
// [threads] and tells each test through RAYPROBE_THREADS_LABEL (1 labelled, 0 not). An unlabelled
// test case that starts a thread fails, naming itself. Threads are seen where they start:
// pthread_create, defined here, counts each start and calls the C library's. Not in sanitizer
// builds, whose runtimes define pthread_create themselves. A labelled test case that starts no
// thread fails too (the label would run it under ThreadSanitizer for nothing).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RAYPROBE_COUNT_THREADS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define RAYPROBE_COUNT_THREADS 0
#endif
#endif
#if !defined(RAYPROBE_COUNT_THREADS) && defined(__linux__)
#define RAYPROBE_COUNT_THREADS 1
#endif

namespace {
std::atomic<unsigned long> threads_started{0};
}  // namespace

#if RAYPROBE_COUNT_THREADS
#include <dlfcn.h>
#include <pthread.h>

extern "C" __attribute__((visibility("default"))) int pthread_create(pthread_t* thread,
                                                                     const pthread_attr_t* attr,
                                                                     void* (*start)(void*),
                                                                     void* arg) {
  using create_fn = int (*)(pthread_t*, const pthread_attr_t*, void* (*)(void*), void*);
  static const create_fn next = reinterpret_cast<create_fn>(dlsym(RTLD_NEXT, "pthread_create"));
  threads_started.fetch_add(1);
  return next(thread, attr, start, arg);
}

namespace {

// The test cases that started a thread without the label, and those labelled that started none.
std::vector<std::string> unlabelled, idle;

struct thread_listener : Catch::TestEventListenerBase {
  using TestEventListenerBase::TestEventListenerBase;
  unsigned long at_start = 0;
  void testCaseStarting(const Catch::TestCaseInfo& info) override {
    TestEventListenerBase::testCaseStarting(info);
    at_start = threads_started.load();
  }
  void testCaseEnded(const Catch::TestCaseStats& stats) override {
    TestEventListenerBase::testCaseEnded(stats);
    const char* label = std::getenv("RAYPROBE_THREADS_LABEL");
    const bool started = threads_started.load() != at_start;
    if (label && std::strcmp(label, "0") == 0 && started) unlabelled.push_back(stats.testInfo.name);
    if (label && std::strcmp(label, "1") == 0 && !started) idle.push_back(stats.testInfo.name);
  }
};

}  // namespace

CATCH_REGISTER_LISTENER(thread_listener)
#endif

int main(int argc, char** argv) {
  const int result = Catch::Session().run(argc, argv);
#if RAYPROBE_COUNT_THREADS
  for (const std::string& name : unlabelled)
    std::fprintf(stderr,
                 "error: the test case \"%s\" starts threads but has no ctest label \"threads\": "
                 "tag it [threads], so that the ThreadSanitizer stage runs it\n",
                 name.c_str());
  for (const std::string& name : idle)
    std::fprintf(
        stderr,
        "error: the test case \"%s\" has the ctest label \"threads\" but starts no thread: "
        "drop its [threads] tag\n",
        name.c_str());
  if (!unlabelled.empty() || !idle.empty()) return result != 0 ? result : 1;
#endif
  return result;
}
