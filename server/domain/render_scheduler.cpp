#include "server/domain/render_scheduler.h"

#include <tbb/info.h>

#include <algorithm>
#include <cstdio>
#include <exception>

namespace de {

RenderScheduler::RenderScheduler(int threads, const Clock& clock)
    : threads_(threads > 0 ? threads : tbb::info::default_concurrency()), clock_(clock), arena_(threads_),
      worker_([this] { loop(); }) {}

RenderScheduler::~RenderScheduler() { stop(); }

bool RenderScheduler::post(Priority p, std::uint64_t owner, std::function<void()> task) {
  {
    std::lock_guard<std::mutex> g(lock_);
    if (stopping_) return false;
    auto& q = queues_[int(p)];
    auto it = std::find_if(q.begin(), q.end(), [&](const OwnerQueue& o) { return o.owner == owner; });
    if (it == q.end()) it = q.insert(q.end(), OwnerQueue{owner, {}});
    it->tasks.push_back({std::move(task), clock_.now()});
    ++counts_[int(p)];
  }
  wake_.notify_one();
  return true;
}

int RenderScheduler::overdue_class(int from, int to) const {
  const auto now = clock_.now();
  for (int p = std::max(1, from); p < to; ++p) {
    if (kMaxWait[std::size_t(p)].count() == 0 || queues_[std::size_t(p)].empty()) continue;
    if (now - queues_[std::size_t(p)].front().tasks.front().queued > kMaxWait[std::size_t(p)]) return p;
  }
  return -1;
}

bool RenderScheduler::take(std::function<void()>& task, int classes) {
  // First a task that has waited too long (the next in turn of its class), then by priority.
  if (const int p = overdue_class(1, classes); p >= 0) {
    take_from(p, task);
    return true;
  }
  for (int p = 0; p < classes; ++p) {
    if (queues_[std::size_t(p)].empty()) continue;
    take_from(p, task);
    return true;
  }
  return false;
}

void RenderScheduler::take_from(int p, std::function<void()>& task) {
  auto& q = queues_[std::size_t(p)];
  OwnerQueue& front = q.front();
  task = std::move(front.tasks.front().run);
  front.tasks.pop_front();
  --counts_[std::size_t(p)];
  if (front.tasks.empty()) q.pop_front();
  else q.splice(q.end(), q, q.begin());  // its turn is over
}

void RenderScheduler::loop() {
  for (;;) {
    std::function<void()> task;
    {
      std::unique_lock<std::mutex> g(lock_);
      wake_.wait(g, [&] { return stopping_ || take(task); });
      if (!task) return;  // stopping
    }
    arena_.execute([&] { run(task); });
  }
}

void RenderScheduler::run(const std::function<void()>& task) {
  // Tasks report their own errors (REST through their futures, sessions to their client);
  // anything that still escapes is a bug worth a line in the log, not a dead render thread.
  try {
    task();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "de-server: render task failed: %s\n", e.what());
  }
}

void RenderScheduler::run_waiting_above(Priority p) {
  if (std::this_thread::get_id() != worker_.get_id()) return;
  // As many as are waiting now: tasks posted meanwhile (16 orbiting sessions post faster than
  // their frames render) wait for the caller's next part, or the caller would never go on.
  std::size_t left = 0;
  {
    std::lock_guard<std::mutex> g(lock_);
    for (int c = 0; c < int(p); ++c) left += counts_[std::size_t(c)];
  }
  for (; left > 0; --left) {
    std::function<void()> task;
    {
      std::lock_guard<std::mutex> g(lock_);
      if (stopping_ || !take(task, int(p))) return;
    }
    run(task);  // already in the arena: the caller's task runs there
  }
  std::function<void()> overdue;
  {
    std::lock_guard<std::mutex> g(lock_);
    const int c = overdue_class(int(p) + 1, kPriorityCount);
    if (stopping_ || c < 0) return;
    take_from(c, overdue);
  }
  run(overdue);
}

void RenderScheduler::stop() {
  {
    std::lock_guard<std::mutex> g(lock_);
    if (stopping_ && !worker_.joinable()) return;
    stopping_ = true;
    stop_requested_ = true;
    for (auto& q : queues_) q.clear();
    counts_.fill(0);
  }
  wake_.notify_all();
  if (worker_.joinable() && worker_.get_id() != std::this_thread::get_id()) worker_.join();
}

std::size_t RenderScheduler::queued(Priority p) const {
  std::lock_guard<std::mutex> g(lock_);
  return counts_[int(p)];
}

}  // namespace de
