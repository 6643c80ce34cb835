// The scheduler: higher classes first, owners in turn within a class, tasks that waited too
// long first (by a hand-set clock), results and errors back through run(), nothing runs after
// stop().
#include "server/domain/render_scheduler.h"

#include "tests/unit/server/domain/test_doubles.h"

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <future>
#include <string>
#include <thread>
#include <vector>

namespace de {
namespace {

// Holds the scheduler's render thread (a batch task of owner 99) until release(), so that tasks
// can be queued first; note(name) makes a task that records its name when it runs.
struct HeldScheduler {
  FakeClock clock;
  RenderScheduler s{1, clock};
  std::promise<void> gate;
  std::mutex lock;
  std::vector<std::string> order;
  HeldScheduler() {
    std::promise<void> started;
    std::shared_future<void> open = gate.get_future().share();
    s.post(Priority::batch, 99, [open, &started] {
      started.set_value();
      open.wait();
    });
    started.get_future().wait();
  }
  std::function<void()> note(std::string what) {
    return [this, what] {
      std::lock_guard<std::mutex> g(lock);
      order.push_back(what);
    };
  }
  void release() { gate.set_value(); }
};

TEST(RenderScheduler, InteractiveBeforeBatchAndOwnersTakeTurns) {
  HeldScheduler held;
  RenderScheduler& s = held.s;
  for (int i = 0; i < 3; ++i) s.post(Priority::batch, 1, held.note("b1"));
  s.post(Priority::batch, 2, held.note("b2"));
  s.post(Priority::refine, 5, held.note("r5"));
  s.post(Priority::interactive, 7, held.note("i7"));
  s.post(Priority::interactive, 7, held.note("i7"));
  s.post(Priority::interactive, 8, held.note("i8"));
  s.post(Priority::request, 3, held.note("q3"));
  held.release();
  // Behind owner 1's own tasks, so everything above has run when it returns.
  s.run(Priority::batch, 1, [] { return 0; });
  const std::vector<std::string> want = {"i7", "i8", "i7", "q3", "r5", "b1", "b2", "b1", "b1"};
  EXPECT_EQ(held.order, want);
}

TEST(RenderScheduler, RunReturnsResultsAndRethrows) {
  RenderScheduler s(2);
  EXPECT_EQ(s.run(Priority::request, 1, [] { return 42; }), 42);
  EXPECT_THROW(s.run(Priority::request, 1, []() -> int { throw std::runtime_error("boom"); }), std::runtime_error);
  EXPECT_EQ(s.threads(), 2);
}

TEST(RenderScheduler, NothingRunsAfterStop) {
  RenderScheduler s(1);
  s.stop();
  std::atomic<bool> ran{false};
  EXPECT_FALSE(s.post(Priority::interactive, 1, [&] { ran = true; }));
  EXPECT_THROW(s.run(Priority::request, 1, [] { return 1; }), std::runtime_error);
  EXPECT_FALSE(ran);
}

TEST(RenderScheduler, ALongTaskLetsMoreUrgentOnesInBetweenItsParts) {
  RenderScheduler s(1);
  std::mutex lock;
  std::vector<std::string> order;
  auto note = [&](const std::string& what) {
    std::lock_guard<std::mutex> g(lock);
    order.push_back(what);
  };
  std::promise<void> queued;
  std::shared_future<void> ready = queued.get_future().share();
  std::promise<void> done, started;
  s.post(Priority::request, 1, [&, ready] {
    note("request part 1");
    started.set_value();
    ready.wait();
    s.run_waiting_above(Priority::request);  // runs the interactive one, not the batch one
    note("request part 2");
    done.set_value();
  });
  started.get_future().wait();
  s.post(Priority::batch, 2, [&] { note("batch"); });
  s.post(Priority::interactive, 3, [&] { note("interactive"); });
  queued.set_value();
  done.get_future().wait();
  s.run(Priority::batch, 4, [] {});  // after the batch task
  EXPECT_EQ(order, (std::vector<std::string>{"request part 1", "interactive", "request part 2", "batch"}));
  s.run_waiting_above(Priority::batch);  // not the scheduler's thread: does nothing, returns
}

// Urgent tasks that keep coming (each posts the next, as orbiting sessions do) get in between
// a long task's parts, but the long task goes on: run_waiting_above runs those waiting when it
// is called, not those posted meanwhile.
TEST(RenderScheduler, ALongTaskGoesOnWhileUrgentTasksKeepComing) {
  RenderScheduler s(1);
  std::atomic<int> urgent{0};
  std::atomic<bool> stop_posting{false};
  std::function<void()> frame = [&] {
    ++urgent;
    if (!stop_posting) s.post(Priority::interactive, 7, frame);
  };
  std::promise<int> parts_done;
  s.post(Priority::request, 1, [&] {
    s.post(Priority::interactive, 7, frame);
    for (int part = 0; part < 5; ++part) s.run_waiting_above(Priority::request);
    parts_done.set_value(urgent.load());
  });
  auto f = parts_done.get_future();
  ASSERT_EQ(f.wait_for(std::chrono::seconds(10)), std::future_status::ready) << "the long task never went on";
  EXPECT_EQ(f.get(), 5);  // one urgent task between each two parts
  stop_posting = true;
  s.run(Priority::batch, 2, [] {});
}

TEST(RenderScheduler, ARequestThatWaitedTooLongGoesBeforeInteractiveFrames) {
  HeldScheduler held;
  RenderScheduler& s = held.s;
  s.post(Priority::request, 1, held.note("request"));
  s.post(Priority::batch, 2, held.note("batch"));
  held.clock.advance(kMaxWait[int(Priority::request)] + std::chrono::milliseconds(1));
  s.post(Priority::interactive, 3, held.note("interactive"));
  held.release();
  s.run(Priority::batch, 2, [] {});
  EXPECT_EQ(held.order, (std::vector<std::string>{"request", "interactive", "batch"}));
}

// A still frame of 1920×1080 with 200 AO samples on 20,000 elements takes minutes; a 2-frame job
// queued behind it once waited them all out. Between two parts of a long task, one task of a
// lower class that has waited past its bound gets in.
TEST(RenderScheduler, ABatchFrameThatWaitedTooLongGetsInBetweenALongTasksParts) {
  FakeClock clock;
  RenderScheduler s(1, clock);
  std::mutex lock;
  std::vector<std::string> order;
  auto note = [&](const std::string& what) {
    std::lock_guard<std::mutex> g(lock);
    order.push_back(what);
  };
  std::promise<void> started, queued, done;
  std::shared_future<void> ready = queued.get_future().share();
  s.post(Priority::refine, 1, [&, ready] {
    started.set_value();
    ready.wait();
    s.run_waiting_above(Priority::refine);  // nothing above; the batch frame has not waited long
    note("part 2");
    clock.advance(kMaxWait[int(Priority::batch)] + std::chrono::milliseconds(1));
    s.run_waiting_above(Priority::refine);  // now it has: one of the job's frames gets in
    note("part 3");
    done.set_value();
  });
  started.get_future().wait();
  s.post(Priority::batch, 2, [&] { note("batch 1"); });
  s.post(Priority::batch, 2, [&] { note("batch 2"); });
  queued.set_value();
  done.get_future().wait();
  s.run(Priority::batch, 3, [] {});
  EXPECT_EQ(order, (std::vector<std::string>{"part 2", "batch 1", "part 3", "batch 2"}));
}

TEST(RenderScheduler, StopTellsTheRunningTaskAndDropsTheQueued) {
  RenderScheduler s(1);
  std::atomic<bool> saw_stop{false};
  std::promise<void> started;
  s.post(Priority::batch, 1, [&] {
    started.set_value();
    while (!s.stopping()) std::this_thread::yield();
    saw_stop = true;
  });
  started.get_future().wait();
  auto dropped = std::async(std::launch::async, [&] { return s.run(Priority::request, 2, [] { return 1; }); });
  while (s.queued(Priority::request) == 0) std::this_thread::yield();
  s.stop();
  EXPECT_TRUE(saw_stop);
  EXPECT_THROW(dropped.get(), std::runtime_error);  // as documented: not the broken promise
}

}  // namespace
}  // namespace de
