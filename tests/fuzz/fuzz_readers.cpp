// Fuzz targets for the host readers: one per file type a user hands to `appfab`, selected at
// compile time by APPFAB_FUZZ_<NAME> (tests/fuzz/CMakeLists.txt builds one executable each).
//   measurement  read_measurement + read_database (appfab.measurement / appfab.database)
//   calibration  read_calibration (appfab.calibration)
//   program      load_program (appfab.program)
//   lens         read_lens_json (appfab.lens)
//   machine      load_machine_file (appfab.cam_machine)
//   toolpath     parse_gcode_text + parse_rml_text (the verifier's G-code and RML-1 parsers)
//   spectrum     read_spectrum_table (colour data CSV, appfab/color/spectrum.h)
// The readers take a path: the input goes to a file in a private folder (InputFile).
// appfab::Error is the expected answer to a bad file. A crash, a sanitizer report,
// a hang or unbounded memory is a failure (libFuzzer stops and writes the input). Any other
// exception (a raw library error the CLI would print as "internal error") is counted and its
// message printed once; with APPFAB_FUZZ_STRICT=1 in the environment it aborts as well.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <set>
#include <string>

#include "appfab/core/error.h"

#if defined(APPFAB_FUZZ_MEASUREMENT)
#include "appfab/io/measurement.h"
#elif defined(APPFAB_FUZZ_CALIBRATION)
#include "appfab/calibration/calibration.h"
#elif defined(APPFAB_FUZZ_PROGRAM)
#include "appfab/device/program_json.h"
#elif defined(APPFAB_FUZZ_LENS)
#include "appfab/lens/design.h"
#elif defined(APPFAB_FUZZ_MACHINE)
#include "appfab/cam/machine.h"
#elif defined(APPFAB_FUZZ_TOOLPATH)
#include "appfab/cam/verify.h"
#elif defined(APPFAB_FUZZ_SPECTRUM)
#include "appfab/color/spectrum.h"
#elif defined(APPFAB_FUZZ_MESH)
#include "appfab/mesh/read.h"
#else
#error "define one APPFAB_FUZZ_<NAME>"
#endif

namespace {

// The file the readers open by name: "input" in a fresh, otherwise empty folder (in /dev/shm when
// there is one), so names a file refers to relative to its folder (a database's measurement_file)
// find nothing there.
struct InputFile {
  std::string path;
  InputFile() {
    std::string base = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    if (const char* t = std::getenv("TMPDIR")) base = t;
    std::string templ = base + "/appfab_fuzz_XXXXXX";
    if (!::mkdtemp(templ.data())) std::abort();
    dir = templ;
    path = dir + "/input";
  }
  ~InputFile() {
    ::unlink(path.c_str());
    ::rmdir(dir.c_str());
  }
  void set(const uint8_t* data, size_t size) {
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) std::abort();
  }

 private:
  std::string dir;
};

void run_reader(const std::string& path, const uint8_t* data, size_t size) {
#if defined(APPFAB_FUZZ_MEASUREMENT)
  (void)data, (void)size;
  try {
    (void)appfab::read_measurement(path);
  } catch (const appfab::Error&) {
  }
  (void)appfab::read_database(path);
#elif defined(APPFAB_FUZZ_CALIBRATION)
  (void)data, (void)size;
  (void)appfab::calibration::read_calibration(path);
#elif defined(APPFAB_FUZZ_PROGRAM)
  (void)data, (void)size;
  (void)appfab::device::load_program(path);
#elif defined(APPFAB_FUZZ_LENS)
  (void)data, (void)size;
  (void)appfab::lens::read_lens_json(path);
#elif defined(APPFAB_FUZZ_MACHINE)
  (void)data, (void)size;
  (void)appfab::cam::load_machine_file(path);
#elif defined(APPFAB_FUZZ_TOOLPATH)
  (void)path;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)appfab::cam::parse_gcode_text(text, "fuzz.nc");
  } catch (const appfab::Error&) {
  }
  appfab::cam::ProgramEnd end;
  (void)appfab::cam::parse_rml_text(text, "fuzz.rml", &end);
#elif defined(APPFAB_FUZZ_SPECTRUM)
  (void)data, (void)size;
  (void)appfab::color::read_spectrum_table(path);
#elif defined(APPFAB_FUZZ_MESH)
  // read_mesh picks the format by the extension: the input as an STL and as an OBJ.
  for (const char* ext : {".stl", ".obj"}) {
    const std::string named = path + ext;
    FILE* f = std::fopen(named.c_str(), "wb");
    if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) std::abort();
    try {
      (void)appfab::mesh::read_mesh(named);
    } catch (const appfab::Error&) {
    }
    ::unlink(named.c_str());
  }
#endif
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static InputFile file;
  static std::set<std::string> foreign;  // messages of non-appfab exceptions seen
  static const bool strict = std::getenv("APPFAB_FUZZ_STRICT") != nullptr;
  file.set(data, size);
  try {
    run_reader(file.path, data, size);
  } catch (const appfab::Error&) {
    // the expected answer to a bad file
  } catch (const std::exception& e) {
    if (foreign.insert(e.what()).second)
      std::fprintf(stderr, "fuzz: not an appfab::Error (%zu so far): %s\n", foreign.size(), e.what());
    if (strict) std::abort();
  }
  return 0;
}
