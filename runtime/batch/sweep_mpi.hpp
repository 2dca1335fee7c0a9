#pragma once
// The MPI side of a sweep (runtime/batch/sweep_mpi.cpp, built when CMake finds MPI; without it a
// sweep is one process). Started by mpirun, rank 0 hands the runs out one at a time to whichever
// rank asks (runs have uneven lengths), every rank writes its own runs' directories, rank 0
// writes sweep.csv.
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <functional>
#include <vector>

#include "core/error.hpp"

namespace robomill::batch::mpi {

struct World {
  int rank = 0, size = 1;
};

// What a rank's run_one says of a run: done (complete or not); interrupted by a stop signal at its
// current step (its directory kept, "status": "interrupted", redone by a resume); or abandoned
// (handed out after the signal, never started).
enum class RunOutcome { complete, failed, abandoned, interrupted };

#ifdef ROBOMILL_HAVE_MPI
// MPI_Init when the process was started by mpirun/srun (OpenMPI's, PMI's or PMIx's environment),
// else a world of one without MPI.
World start();
// MPI_Finalize (when start() initialized MPI).
void finish();
// Whether every rank may go on (each says for itself); *first_go tells whether rank 0 could.
bool agree(const World& world, bool go, bool* first_go);
// Runs `todo` over the ranks: rank 0 keeps a local worker thread and answers the others' requests
// from its main thread; on_done(run, outcome) is called on rank 0 for every run done on any rank
// (from either of its threads). No run is handed out once `stop` is set. Returns on rank 0 the
// mean time a rank waited for its next run id after a run, in seconds (0 elsewhere).
double distribute(const World& world, const std::vector<size_t>& todo,
                  const std::function<RunOutcome(size_t)>& run_one,
                  const std::function<void(size_t, RunOutcome)>& on_done, const std::atomic<bool>& stop);
#else
// Built without MPI, but started by mpirun: every process would run the whole sweep into OUT.
inline World start() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
    if (const char* size = std::getenv(name); size && std::atoi(size) > 1)
      throw UserError(
          "this robomill was built without MPI (no libopenmpi-dev when it was configured), so under mpirun "
          "each process would run the whole sweep: rebuild it with MPI, or split the sweep with --shard I/N");
  return {};
}
inline void finish() {}
inline bool agree(const World&, bool go, bool* first_go) { return *first_go = go; }
inline double distribute(const World&, const std::vector<size_t>&, const std::function<RunOutcome(size_t)>&,
                         const std::function<void(size_t, RunOutcome)>&, const std::atomic<bool>&) {
  return 0;
}
#endif

}  // namespace robomill::batch::mpi
