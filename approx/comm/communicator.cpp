#include "approx/comm/communicator.h"

#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <numeric>

namespace de {

struct Communicator::Handle {
  MPI_Comm comm;
};

namespace {

// Message sizes and displacements are C ints in MPI.
int count_of(std::size_t bytes) {
  if (bytes > std::size_t(INT_MAX)) throw std::length_error("communicator: a message of more than 2 GiB");
  return int(bytes);
}

// Starts MPI once, the first time world() is asked for, and stops it when the process exits
// (after main returns, the last static to go).
struct MpiRuntime {
  MpiRuntime() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    // A rank's errors come back as codes; agree() and abort() then decide for all.
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  }
  ~MpiRuntime() {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
};

void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(std::string("MPI ") + what + ": " + std::string(text, std::size_t(length)));
}

}  // namespace

bool Communicator::launched() {
  // OpenMPI's mpirun, Slurm's srun with PMIx, or PMI-2.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(name)) return true;
  return false;
}

Communicator::Communicator(std::shared_ptr<const Handle> handle) : handle_(std::move(handle)) {
  if (!handle_) return;
  MPI_Comm_rank(handle_->comm, &rank_);
  MPI_Comm_size(handle_->comm, &size_);
}

const Communicator& Communicator::world() {
  static const Communicator world = [] {
    if (!launched()) return Communicator(nullptr);
    static MpiRuntime runtime;
    return Communicator(std::make_shared<const Handle>(Handle{MPI_COMM_WORLD}));
  }();
  return world;
}

const Communicator& Communicator::self() {
  static const Communicator alone(nullptr);
  return alone;
}

std::vector<Bytes> Communicator::exchange(const std::vector<Bytes>& to) const {
  if (int(to.size()) != size_) throw std::logic_error("Communicator::exchange: one message per rank");
  if (!handle_) return to;
  const std::size_t ranks = std::size_t(size_);
  std::vector<int> send_counts(ranks), send_at(ranks), recv_counts(ranks), recv_at(ranks);
  std::size_t total = 0;
  for (int r = 0; r < size_; ++r) {
    send_at[std::size_t(r)] = count_of(total);
    send_counts[std::size_t(r)] = count_of(to[std::size_t(r)].size());
    total += to[std::size_t(r)].size();
  }
  Bytes out(total);
  for (int r = 0; r < size_; ++r)
    if (!to[std::size_t(r)].empty())
      std::memcpy(out.data() + send_at[std::size_t(r)], to[std::size_t(r)].data(), to[std::size_t(r)].size());
  check(MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, handle_->comm), "all-to-all counts");
  std::size_t received = 0;
  for (int r = 0; r < size_; ++r) {
    recv_at[std::size_t(r)] = count_of(received);
    received += std::size_t(recv_counts[std::size_t(r)]);
  }
  Bytes in(received);
  count_of(received);
  check(MPI_Alltoallv(out.data(), send_counts.data(), send_at.data(), MPI_BYTE, in.data(), recv_counts.data(), recv_at.data(),
                      MPI_BYTE, handle_->comm),
        "all-to-all");
  std::vector<Bytes> from(ranks);
  for (int r = 0; r < size_; ++r) {
    const auto first = in.begin() + recv_at[std::size_t(r)];
    from[std::size_t(r)].assign(first, first + recv_counts[std::size_t(r)]);
  }
  return from;
}

std::vector<Bytes> Communicator::all_gather(const Bytes& mine) const {
  if (!handle_) return {mine};
  const int count = count_of(mine.size());
  const std::size_t ranks = std::size_t(size_);
  std::vector<int> counts(ranks), at(ranks);
  check(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, handle_->comm), "all-gather counts");
  std::size_t total = 0;
  for (int r = 0; r < size_; ++r) {
    at[std::size_t(r)] = count_of(total);
    total += std::size_t(counts[std::size_t(r)]);
  }
  Bytes all(total);
  check(MPI_Allgatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), at.data(), MPI_BYTE, handle_->comm),
        "all-gather");
  std::vector<Bytes> out(ranks);
  for (int r = 0; r < size_; ++r)
    out[std::size_t(r)].assign(all.begin() + at[std::size_t(r)], all.begin() + at[std::size_t(r)] + counts[std::size_t(r)]);
  return out;
}

Bytes Communicator::broadcast(const Bytes& bytes, int root) const {
  if (!handle_) return bytes;
  std::uint64_t size = bytes.size();
  check(MPI_Bcast(&size, 1, MPI_UINT64_T, root, handle_->comm), "broadcast size");
  Bytes out = rank_ == root ? bytes : Bytes(static_cast<std::size_t>(size));
  check(MPI_Bcast(out.data(), count_of(out.size()), MPI_BYTE, root, handle_->comm), "broadcast");
  return out;
}

void Communicator::send(int to, const Bytes& bytes) const {
  if (!handle_) throw std::logic_error("Communicator::send: one rank has no one to send to");
  check(MPI_Send(bytes.data(), count_of(bytes.size()), MPI_BYTE, to, 0, handle_->comm), "send");
}

Bytes Communicator::receive(int from) const {
  if (!handle_) throw std::logic_error("Communicator::receive: one rank has no one to receive from");
  MPI_Status status;
  check(MPI_Probe(from, 0, handle_->comm, &status), "probe");
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  Bytes out(static_cast<std::size_t>(count));
  check(MPI_Recv(out.data(), count, MPI_BYTE, from, 0, handle_->comm, MPI_STATUS_IGNORE), "receive");
  return out;
}

std::uint64_t Communicator::sum(std::uint64_t value) const {
  if (!handle_) return value;
  std::uint64_t out = 0;
  check(MPI_Allreduce(&value, &out, 1, MPI_UINT64_T, MPI_SUM, handle_->comm), "sum");
  return out;
}

std::vector<std::uint64_t> Communicator::sums(const std::vector<std::uint64_t>& values) const {
  if (!handle_) return values;
  std::vector<std::uint64_t> out(values.size());
  check(MPI_Allreduce(values.data(), out.data(), count_of(values.size()), MPI_UINT64_T, MPI_SUM, handle_->comm), "sums");
  return out;
}

std::vector<std::uint64_t> Communicator::sums_before(const std::vector<std::uint64_t>& values) const {
  std::vector<std::uint64_t> out(values.size(), 0);
  if (!handle_) return out;
  check(MPI_Exscan(values.data(), out.data(), count_of(values.size()), MPI_UINT64_T, MPI_SUM, handle_->comm), "sums before");
  if (rank_ == 0) std::fill(out.begin(), out.end(), 0);  // MPI leaves rank 0's undefined
  return out;
}

double Communicator::max(double value) const {
  if (!handle_) return value;
  double out = 0;
  check(MPI_Allreduce(&value, &out, 1, MPI_DOUBLE, MPI_MAX, handle_->comm), "max");
  return out;
}

void Communicator::agree(const std::string& failure) const {
  if (size_ == 1) {  // no other rank to name
    if (!failure.empty()) throw RankError(failure);
    return;
  }
  const int mine = failure.empty() ? size_ : rank_;
  int first = size_;
  check(MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, handle_->comm), "agree");
  if (first == size_) return;
  const std::string text = "rank " + std::to_string(first) + ": " + failure;
  const Bytes message = broadcast(
      Bytes(reinterpret_cast<const std::byte*>(text.data()), reinterpret_cast<const std::byte*>(text.data()) + text.size()),
      first);
  throw RankError(std::string(reinterpret_cast<const char*>(message.data()), message.size()));
}

void DeferredFailure::agree(const Communicator& comm) const {
  if (comm.size() == 1 && error_) std::rethrow_exception(error_);
  comm.agree(message_);
}

void Communicator::abort(int code) const {
  if (handle_) MPI_Abort(handle_->comm, code);
  std::exit(code);
}

}  // namespace de
