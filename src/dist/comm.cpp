#include "dist/comm.h"

#include <cstdlib>
#include <limits>

#ifdef PEAKCAST_HAVE_MPI
#include <mpi.h>
#endif

namespace peakcast::dist {

namespace {

bool gActive = false;
int gRank = 0, gSize = 1;

#ifdef PEAKCAST_HAVE_MPI
void finalizeAtExit() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

// Counts as int (MPI's) with the sizes checked: a buffer over 2 GiB is split by the caller.
int asCount(std::size_t n) {
  if (n > std::size_t(std::numeric_limits<int>::max())) abortAll(1);
  return int(n);
}
#endif

}  // namespace

bool built() {
#ifdef PEAKCAST_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

Status initialize(int* argc, char*** argv) {
#ifdef PEAKCAST_HAVE_MPI
  if (gActive || !launched()) return Status::ok();
  int provided = 0;
  if (MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    return Status::failure("MPI_Init_thread failed");
  MPI_Comm_rank(MPI_COMM_WORLD, &gRank);
  MPI_Comm_size(MPI_COMM_WORLD, &gSize);
  gActive = true;
  std::atexit(finalizeAtExit);
#else
  (void)argc;
  (void)argv;
#endif
  return Status::ok();
}

bool active() { return gActive; }
int rank() { return gRank; }
int size() { return gSize; }

std::string libraryVersion() {
#ifdef PEAKCAST_HAVE_MPI
  char b[MPI_MAX_LIBRARY_VERSION_STRING];
  int n = 0;
  MPI_Get_library_version(b, &n);
  std::string s(b, std::size_t(n));
  if (const auto nl = s.find_first_of("\r\n,"); nl != std::string::npos) s.resize(nl);
  return s;
#else
  return "";
#endif
}

void barrier() {
#ifdef PEAKCAST_HAVE_MPI
  if (gActive) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

long long allMax(long long v) {
#ifdef PEAKCAST_HAVE_MPI
  if (gActive) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_LONG_LONG, MPI_MAX, MPI_COMM_WORLD);
#endif
  return v;
}

double allMax(double v) {
#ifdef PEAKCAST_HAVE_MPI
  if (gActive) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
#endif
  return v;
}

double allSum(double v) {
#ifdef PEAKCAST_HAVE_MPI
  if (gActive) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
#endif
  return v;
}

std::vector<std::vector<std::uint8_t>> gather(const std::vector<std::uint8_t>& mine, int root) {
  std::vector<std::vector<std::uint8_t>> out;
  if (!gActive || gSize == 1) {
    out.push_back(mine);
    return out;
  }
#ifdef PEAKCAST_HAVE_MPI
  int n = asCount(mine.size());
  const std::size_t ranks = std::size_t(gSize);
  std::vector<int> counts(ranks, 0), displs(ranks, 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, root, MPI_COMM_WORLD);
  std::vector<std::uint8_t> all;
  if (gRank == root) {
    std::size_t total = 0;
    for (int r = 0; r < gSize; ++r) {
      displs[std::size_t(r)] = asCount(total);
      total += std::size_t(counts[std::size_t(r)]);
    }
    all.resize(total);
  }
  MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE, root, MPI_COMM_WORLD);
  if (gRank == root)
    for (int r = 0; r < gSize; ++r)
      out.emplace_back(all.begin() + displs[std::size_t(r)], all.begin() + displs[std::size_t(r)] + counts[std::size_t(r)]);
#endif
  return out;
}

void broadcast(std::vector<std::uint8_t>& data, int root) {
#ifdef PEAKCAST_HAVE_MPI
  if (!gActive || gSize == 1) return;
  long long n = (long long)data.size();
  MPI_Bcast(&n, 1, MPI_LONG_LONG, root, MPI_COMM_WORLD);
  data.resize(std::size_t(n));
  MPI_Bcast(data.data(), asCount(data.size()), MPI_BYTE, root, MPI_COMM_WORLD);
#else
  (void)data;
  (void)root;
#endif
}

std::vector<std::vector<std::uint8_t>> allToAll(const std::vector<std::vector<std::uint8_t>>& send) {
  if (!gActive || gSize == 1) return {send.empty() ? std::vector<std::uint8_t>{} : send[0]};
  std::vector<std::vector<std::uint8_t>> recv;
  recv.resize(std::size_t(gSize));
#ifdef PEAKCAST_HAVE_MPI
  const std::size_t n = std::size_t(gSize);
  std::vector<int> sc(n), rc(n), sd(n), rd(n);
  std::vector<std::uint8_t> sbuf;
  for (int r = 0; r < gSize; ++r) {
    sd[std::size_t(r)] = asCount(sbuf.size());
    sc[std::size_t(r)] = asCount(send[std::size_t(r)].size());
    sbuf.insert(sbuf.end(), send[std::size_t(r)].begin(), send[std::size_t(r)].end());
  }
  MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::size_t total = 0;
  for (int r = 0; r < gSize; ++r) {
    rd[std::size_t(r)] = asCount(total);
    total += std::size_t(rc[std::size_t(r)]);
  }
  std::vector<std::uint8_t> rbuf(total);
  MPI_Alltoallv(sbuf.data(), sc.data(), sd.data(), MPI_BYTE, rbuf.data(), rc.data(), rd.data(), MPI_BYTE, MPI_COMM_WORLD);
  for (int r = 0; r < gSize; ++r)
    recv[std::size_t(r)].assign(rbuf.begin() + rd[std::size_t(r)], rbuf.begin() + rd[std::size_t(r)] + rc[std::size_t(r)]);
#endif
  return recv;
}

void abortAll(int code) {
#ifdef PEAKCAST_HAVE_MPI
  if (gActive) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace peakcast::dist
