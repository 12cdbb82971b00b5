// --mpi for the heavy commands (docs/mpi.md): `mpirun -np K appfab optics mc ... --mpi` runs the
// command's fixed blocks on K processes (sdk/mpi) with the same result, bit for bit, as one process.
// Built only with MPI (APPFAB_MPI); the flag then exists on each command listed in kMpiCommands.
#include <memory>
#include <string>
#include <vector>

#include "appfab/core/blocks.h"
#include "appfab/core/progress.h"
#include "appfab/mpi/mpi_executor.h"
#include "cli.h"

namespace appfab::cli {
namespace {

// The commands whose work is split in blocks (core/blocks.h), as paths of subcommand names.
const std::vector<std::vector<std::string>> kMpiCommands = {
    {"optics", "mc"}, {"optics", "table", "build"}, {"bench", "validate"}};

// Lives until exit: MPI is finalised after main() returns, on every path that returns.
std::unique_ptr<mpi::MpiSession> g_session;
std::unique_ptr<mpi::MpiExecutor> g_executor;

void start_mpi() {
  if (g_session) return;
  g_session = std::make_unique<mpi::MpiSession>(nullptr, nullptr);
  g_executor = std::make_unique<mpi::MpiExecutor>(*g_session);
  set_process_executor(g_executor.get());
  if (!g_executor->is_lead()) Progress::set_global_enabled(false);  // progress from rank 0 only
}

void register_mpi(CLI::App& app, Globals&) {
  for (const auto& path : kMpiCommands) {
    CLI::App* sub = &app;
    for (const std::string& name : path) sub = sub ? sub->get_subcommand_ptr(name).get() : nullptr;
    if (!sub) continue;  // a command this executable does not have
    // The flag's callback runs while the command line is parsed, before the command's own callback.
    sub->add_flag_callback(
        "--mpi", start_mpi,
        "Run on the processes of the MPI job this one belongs to (mpirun/srun; docs/mpi.md); "
        "the result does not depend on their number");
  }
}

}  // namespace
APPFAB_CLI_COMMAND(1000, register_mpi);
}  // namespace appfab::cli
