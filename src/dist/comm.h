// peakcast — the one MPI communicator peakcast uses (#22: sharded sweeps, distributed
// rendering), behind a small interface that also builds without MPI. Without MPI, or when
// the process was not started by an MPI launcher, it is rank 0 of 1 and every collective is
// the identity.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "peakcast/status.h"

namespace peakcast::dist {

/// Whether this peakcast was built with MPI (CMake found OpenMPI: openmpi-bin, libopenmpi-dev).
bool built();

/// Whether an MPI launcher started this process (mpirun / mpiexec / srun set their rank
/// variables: OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_SIZE). peakcast initializes MPI only then,
/// so a plain `peakcast` never pays for (or prints from) MPI's start-up.
bool launched();

/// Initializes MPI once when built() and launched() (MPI_THREAD_FUNNELED: only the main thread
/// calls MPI). Idempotent; finalize() is registered with atexit.
Status initialize(int* argc, char*** argv);

/// True between initialize() and exit when MPI is running (size() may still be 1).
bool active();
int rank();
int size();

/// The MPI implementation's version line ("" without MPI), for the outputs' records.
std::string libraryVersion();

void barrier();

/// The largest / smallest value over ranks (exit codes, times, memory peaks).
long long allMax(long long v);
double allMax(double v);
double allSum(double v);

/// Every rank's buffer, on `root` (others get an empty list).
std::vector<std::vector<std::uint8_t>> gather(const std::vector<std::uint8_t>& mine, int root = 0);

/// root's buffer, on every rank.
void broadcast(std::vector<std::uint8_t>& data, int root = 0);

/// Personalised all-to-all: send[r] goes to rank r; returns what rank r sent here, by r.
std::vector<std::vector<std::uint8_t>> allToAll(const std::vector<std::vector<std::uint8_t>>& send);

/// Ends every rank with `code` (MPI_Abort when active, else std::exit).
[[noreturn]] void abortAll(int code);

}  // namespace peakcast::dist
