// appfab editor --pigments P.json [--recipe R.json] [--target M.json] [--port N] [--listen ADDR]
//                [--export-dir DIR] [--thickness-mm D] [--illuminant NAME] [--lab-step E]
//                [--sigma-t-scale S] [--sample-g G]
// The appearance editor of spec §3.7 (Fig. 3.7) as a web page (docs/editor.md): serves it on
// 127.0.0.1 (another interface only with --listen, with a warning), prints the URL on stdout, logs
// each request on stderr, and stops cleanly on Ctrl-C or SIGTERM (exit 0).
#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <iostream>
#include <thread>

#include "appfab/core/error.h"
#include "appfab/editor_server/server.h"
#include "appfab/editor_server/session.h"
#include "cli.h"
#include "outputs.h"

namespace appfab::cli {
namespace {

void register_editor(CLI::App& app, Globals&) {
  auto* sub =
      app.add_subcommand("editor", "Serve the appearance editor (colour and translucency variations, §3.7)");
  static editor_server::SessionInputs inputs;
  static editor_server::ServerOptions server;
  server.port = 8642;
  reads(sub->add_option("--pigments", inputs.pigments_path, "Pigment set (appfab.pigments)")->required());
  reads(sub->add_option("--recipe", inputs.recipe_path,
                        "Start from this recipe (default: 0.1 % of each pigment)"));
  reads(sub->add_option("--target", inputs.target_path,
                        "Target measurement (ΔE00, its colour and shadow edge)"));
  sub->add_option("--port", server.port, "TCP port; 0 picks a free one (the URL is printed)")
      ->capture_default_str();
  sub->add_option("--listen", server.listen_address,
                  "Address to listen on; other than 127.0.0.1 or ::1 the page is reachable from the network")
      ->capture_default_str();
  // Not declared as an output folder: the folder may hold the inputs (the export refuses to replace
  // one of them by identity when it writes).
  sub->add_option("--export-dir", inputs.export_dir, "Folder the page's export writes recipe and plan into")
      ->capture_default_str();
  sub->add_option("--thickness-mm", inputs.thickness_mm,
                  "Sample thickness (default: the recipe's, else the target's)");
  sub->add_option("--illuminant", inputs.illuminant, "D65, A, E or planck:<kelvin>")->capture_default_str();
  sub->add_option("--lab-step", inputs.options.lab_step, "Colour step, ΔE*ab")->capture_default_str();
  sub->add_option("--sigma-t-scale", inputs.options.sigma_t_scale,
                  "Translucency step s (T scales <sigma_t> by s)")
      ->capture_default_str();
  sub->add_option("--sample-g", inputs.options.gamut.dilution.sample_g,
                  "Cured sample weight of the weighing plan, g")
      ->capture_default_str();
  sub->add_option("--threads", inputs.options.threads,
                  "Threads for the twelve variations (results do not depend on it)")
      ->capture_default_str();
  sub->callback([] {
    server.validate();
    editor_server::Session session(inputs);

    // SIGINT and SIGTERM are taken by one thread (sigwait) that stops the server; every other thread,
    // the server's workers included, has them blocked.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

    editor_server::Server http(session, server, std::cerr);
    http.bind();
    const bool loopback = server.listen_address == "127.0.0.1" || server.listen_address == "::1" ||
                          server.listen_address == "localhost";
    if (!loopback)
      std::cerr << "appfab editor: warning: listening on " << server.listen_address
                << ": anyone who can reach it can drive the editor and make it write files in --export-dir '"
                << inputs.export_dir << "' (there is no authentication)" << std::endl;
    std::atomic<bool> signalled{false};
    std::thread waiter([&] {
      int sig = 0;
      sigwait(&stop_signals, &sig);
      signalled = true;
      http.stop();
    });
    std::cout << http.url() << std::endl;
    std::cerr << "appfab editor: serving " << http.url() << " (Ctrl-C stops)" << std::endl;
    http.run();
    if (!signalled) pthread_kill(waiter.native_handle(), SIGTERM);  // the server stopped by itself
    waiter.join();
    std::cerr << "appfab editor: stopped" << std::endl;
  });
}

}  // namespace
APPFAB_CLI_COMMAND(76, register_editor);  // after `color` (75)
}  // namespace appfab::cli
