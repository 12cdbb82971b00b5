// A program outside appfab that links the installed SDK (find_package(appfab) or pkg-config appfab):
// it looks up rho in the shipped table (spec eq. 3.2) and checks it against the exact discrete-ordinates
// solution, which the table's documentation bounds to 3e-6 relative for albedo >= 0.9, tau >= 0.1
// (optics/rho_table.h), and inverts it back to the albedo. Exit 0 when every check holds.
//   rho_check EXPECTED_DATA_DIR   the installed data folder the library must read the table from
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "appfab/core/error.h"
#include "appfab/core/paths.h"
#include "appfab/optics/rho_table.h"
#include "appfab/optics/rte_slab.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: rho_check EXPECTED_DATA_DIR\n");
    return 2;
  }
  try {
    namespace fs = std::filesystem;
    const std::string data = appfab::data_dir();
    if (fs::weakly_canonical(data) != fs::weakly_canonical(argv[1])) {
      std::fprintf(stderr, "FAIL: the library reads its data from '%s', not the installed '%s'\n",
                   data.c_str(), argv[1]);
      return 1;
    }
    const appfab::optics::RhoTable& table = appfab::optics::RhoTable::builtin();
    int failures = 0;
    for (const double albedo : {0.9, 0.99, 0.999}) {
      for (const double tau : {0.5, 10.0, 200.0}) {
        const double rho = table.rho(albedo, tau);
        appfab::optics::RteMedium m;
        m.albedo = albedo;
        m.eta = table.eta();
        const double exact = appfab::optics::RteSolver(m).solve(tau).diffuse_reflectance /
                             appfab::optics::rho_exit_normalization(m.eta);
        const double back = table.albedo_from_rho(rho, tau);
        const bool ok = std::fabs(rho - exact) <= 1e-5 * exact && std::fabs(back - albedo) <= 1e-6;
        std::printf("albedo %.3f tau %6.1f: rho %.7f exact %.7f albedo back %.8f %s\n", albedo, tau, rho,
                    exact, back, ok ? "ok" : "FAIL");
        failures += ok ? 0 : 1;
      }
    }
    return failures == 0 ? 0 : 1;
  } catch (const appfab::Error& e) {
    std::fprintf(stderr, "FAIL: %s\n", e.what());
    return 1;
  }
}
