// The ranks of a distributed run (de-extract and de-approx under mpirun or srun) and the few
// ways they talk: every rank to every other in one round, gathers, a token passed rank to rank,
// sums, and agreeing that something failed. MPI does the work; a process not started by a
// launcher is one rank on its own and starts no MPI at all, so the tools run as before.
//
// Messages are bytes; values_of / bytes_of turn vectors of plain structs into them and back.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace de {

using Bytes = std::vector<std::byte>;

// What a rank reported as failed (Communicator::agree): every rank throws it, with one message.
class RankError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Communicator {
 public:
  // The ranks this process was launched with: all of them under mpirun or srun (MPI starts on
  // the first call and stops at exit), else this process alone.
  static const Communicator& world();
  // This process alone, however it was launched: what a distributed run is checked against.
  static const Communicator& self();
  // True when the launcher started this process as one of several ranks' worth of MPI.
  static bool launched();

  int rank() const { return rank_; }
  int size() const { return size_; }

  // One round of every rank to every other: to[r] goes to rank r (to.size() == size()); the
  // result holds what each rank sent to this one.
  std::vector<Bytes> exchange(const std::vector<Bytes>& to) const;
  // Every rank's bytes, in rank order, on every rank.
  std::vector<Bytes> all_gather(const Bytes& mine) const;
  // root's bytes on every rank.
  Bytes broadcast(const Bytes& bytes, int root) const;
  // Point to point, for a token that goes from rank to rank.
  void send(int to, const Bytes& bytes) const;
  Bytes receive(int from) const;
  std::uint64_t sum(std::uint64_t value) const;
  // Element by element over ranks: the sums, and the sums over the ranks before this one.
  std::vector<std::uint64_t> sums(const std::vector<std::uint64_t>& values) const;
  std::vector<std::uint64_t> sums_before(const std::vector<std::uint64_t>& values) const;
  double max(double value) const;
  // Collective: every rank says what failed on it ("" for nothing). If any rank failed, every
  // rank throws RankError with the first failed rank's message, prefixed "rank R: " when there
  // is more than one.
  void agree(const std::string& failure) const;
  // Ends every rank at once, for a failure the others cannot learn of in agree().
  [[noreturn]] void abort(int code) const;

 private:
  struct Handle;
  explicit Communicator(std::shared_ptr<const Handle> handle);
  std::shared_ptr<const Handle> handle_;  // null: this process alone
  int rank_ = 0, size_ = 1;
};

// A failure of this rank in a step all ranks go through together (a rank that writes, a rank
// that reads its part): kept instead of thrown, so that the rank still takes part in what the
// others wait for, and told to all at the next agree(). In one process agree() rethrows the
// exception itself, its type intact.
class DeferredFailure {
 public:
  // Runs `step` unless a failure is kept already; keeps what it throws.
  template <class Step>
  void attempt(Step&& step) {
    if (error_) return;
    try {
      step();
    } catch (const std::exception& e) {
      error_ = std::current_exception();
      message_ = e.what();
    }
  }
  bool failed() const { return error_ != nullptr; }
  // Collective: throws on every rank if any rank kept a failure.
  void agree(const Communicator& comm) const;

 private:
  std::exception_ptr error_;
  std::string message_;
};

template <class T>
Bytes bytes_of(const std::vector<T>& values) {
  static_assert(std::is_trivially_copyable_v<T>);
  Bytes out(values.size() * sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), values.data(), out.size());
  return out;
}

template <class T>
std::vector<T> values_of(const Bytes& bytes) {
  static_assert(std::is_trivially_copyable_v<T>);
  if (bytes.size() % sizeof(T) != 0) throw std::logic_error("values_of: a message is not a whole number of values");
  std::vector<T> out(bytes.size() / sizeof(T));
  if (!out.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

}  // namespace de
