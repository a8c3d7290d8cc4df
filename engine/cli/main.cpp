// wingbeat: the command line of the engine.
//   wingbeat presets                         list presets with their names
//   wingbeat validate SPEC [--set P=V ...]   print every schema and physics problem, exit 2
//   wingbeat run SPEC|--preset ID [--set /json/pointer=value ...] --out DIR [--quiet]
//                [--max-memory-mb N]   (a CFD or flexible-wing CFD run above N MiB is refused,
//                                       default 2048)
//   wingbeat render RESULT.json --out DIR [--plot NAME ...] [--width PX] [--height PX]
//                   [--cycles N] [--quantities a,b,...]   plots of a result as PNG files
// Exit codes: 0 success, 1 run failed (numerical) or cancelled, 2 bad input or unreadable
// file, 64 bad command line.
#include "study/cfd_run.hpp"
#include "study/flexible_wing_run.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <unistd.h>

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

int usage(std::ostream &out, int code) {
  out << "usage:\n"
         "  wingbeat presets\n"
         "  wingbeat validate SPEC.json [--set /json/pointer=value ...]\n"
         "  wingbeat run (SPEC.json | --preset ID) [--set /json/pointer=value ...] --out DIR "
         "[--quiet] [--progress-fd FD] [--max-memory-mb N]\n"
         "  wingbeat render RESULT.json --out DIR [--plot NAME ...] [--width PX] [--height PX]\n"
         "                  [--cycles N] [--quantities a,b,...]\n"
         "  wingbeat schema (run_spec | result)\n"
         "Exit codes: 0 ok, 1 run failed, 2 invalid input, 64 usage.\n";
  return code;
}

int report(const wb::SimError &e) {
  std::cerr << "wingbeat: "
            << (e.kind() == wb::ErrorKind::kIo ? "input/output error" : "invalid input") << ":\n";
  for (const auto &p : e.problems())
    std::cerr << "  " << (p.pointer.empty() ? "(document)" : p.pointer) << ": " << p.message
              << "\n";
  return e.kind() == wb::ErrorKind::kNumerical ? 1 : 2;
}

// `wingbeat render` is the program wingbeat-render next to this one: plotting needs OSMesa,
// FreeType and libpng (and Mesa's LLVM), which a simulation does not, so `wingbeat run` stays
// small and starts fast, also under the service's memory limit for child runs
int exec_render(int argc, char **argv) {
  std::error_code ec;
  auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec)
    self = argv[0];
  const auto tool = self.parent_path() / "wingbeat-render";
  std::vector<char *> args;
  std::string name = tool.string();
  args.push_back(name.data());
  for (int i = 2; i < argc; ++i)
    args.push_back(argv[i]);
  args.push_back(nullptr);
  ::execv(name.c_str(), args.data());
  std::cerr << "wingbeat: cannot start " << name << " (" << std::strerror(errno)
            << "); it is built with wingbeat (target wingbeat-render)\n";
  return 2;
}

} // namespace

int main(int argc, char **argv) {
  if (argc < 2)
    return usage(std::cerr, 64);
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help")
    return usage(std::cout, 0);
  try {
    if (cmd == "presets") {
      for (const auto &[id, doc] : wb::presets())
        std::cout << id << "\t" << doc.value("name", "") << "\n";
      return 0;
    }
    if (cmd == "schema") {
      if (argc != 3)
        return usage(std::cerr, 64);
      const std::string which = argv[2];
      std::cout << (which == "result" ? wb::result_schema_text() : wb::run_spec_schema_text());
      return 0;
    }
    if (cmd == "render")
      return exec_render(argc, argv);
    if (cmd != "validate" && cmd != "run")
      return usage(std::cerr, 64);

    wb::Json spec;
    std::filesystem::path base_dir = ".", out_dir;
    std::vector<std::string> sets;
    bool have_spec = false, quiet = false;
    int progress_fd = -1;
    double max_memory_bytes = wb::kDefaultMaxCfdMemoryBytes;
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&](const char *what) -> std::string {
        if (i + 1 >= argc) {
          std::cerr << "wingbeat: " << a << " needs " << what << "\n";
          std::exit(usage(std::cerr, 64));
        }
        return argv[++i];
      };
      if (a == "--preset") {
        spec = wb::Json{{"preset", next("a preset id")}};
        have_spec = true;
      } else if (a == "--set") {
        sets.push_back(next("/json/pointer=value"));
      } else if (a.rfind("--set=", 0) == 0) {
        sets.push_back(a.substr(6));
      } else if (a == "--out") {
        out_dir = next("a directory");
      } else if (a == "--quiet") {
        quiet = true;
      } else if (a == "--progress-fd") {
        const std::string v = next("a file descriptor");
        progress_fd = std::atoi(v.c_str());
        if (progress_fd < 1 || std::to_string(progress_fd) != v) {
          std::cerr << "wingbeat: --progress-fd needs a file descriptor number\n";
          return usage(std::cerr, 64);
        }
      } else if (a == "--max-memory-mb") {
        const std::string v = next("a size in MiB");
        char *end = nullptr;
        const double mb = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0' || !(mb > 0 && mb < 1e9)) {
          std::cerr << "wingbeat: --max-memory-mb needs a positive number of MiB\n";
          return usage(std::cerr, 64);
        }
        max_memory_bytes = mb * 1048576.0;
      } else if (!a.empty() && a[0] != '-' && !have_spec) {
        spec = wb::read_json_file(a);
        base_dir = std::filesystem::path(a).parent_path();
        if (base_dir.empty())
          base_dir = ".";
        have_spec = true;
      } else {
        std::cerr << "wingbeat: unexpected argument '" << a << "'\n";
        return usage(std::cerr, 64);
      }
    }
    if (!have_spec)
      return usage(std::cerr, 64);
    const wb::RunConfig cfg = wb::load_config(spec, base_dir, sets);
    if (cfg.cfd.enabled) {
      // the size of a CFD run is known before it starts: refuse one above the memory limit
      const std::vector<wb::Problem> over = wb::cfd_limit_problems(cfg.cfd, max_memory_bytes, 0);
      if (!over.empty())
        throw wb::SimError(wb::ErrorKind::kInvalidInput, over);
    }
    if (cfg.flexible_wing.enabled) {
      const std::vector<wb::Problem> over =
          wb::flexible_wing_limit_problems(cfg.flexible_wing, max_memory_bytes, 0);
      if (!over.empty())
        throw wb::SimError(wb::ErrorKind::kInvalidInput, over);
    }
    if (cmd == "validate" && cfg.flexible_wing.enabled) {
      const wb::FlexibleWingEstimate e = wb::estimate_flexible_wing(cfg.flexible_wing);
      const auto &fw = cfg.flexible_wing;
      std::cout << "valid: 2D " << (fw.setup.flexible ? "flexible" : "rigid") << " wing strip, "
                << e.cells_x << " x " << e.cells_y << " cells (" << fw.setup.cells_per_chord
                << " per chord), " << e.steps_per_cycle << " steps per wingbeat, "
                << (fw.options.trim ? "at most " : "about ") << e.flexible_cycles + e.rigid_cycles
                << " wingbeats (" << (fw.options.trim ? "trim with every iteration counted, " : "")
                << (fw.options.derivatives ? "derivatives, " : "")
                << (fw.options.rigid_comparison ? "rigid comparison, " : "") << e.cell_steps
                << " cell steps, " << (fw.options.trim ? "at most about " : "about ") << e.seconds
                << " s on " << fw.setup.threads << (fw.setup.threads == 1 ? " thread" : " threads")
                << ", " << e.bytes / 1048576.0 << " MiB)\n";
      return 0;
    }
    if (cmd == "validate" && cfg.cfd.enabled) {
      const wb::CfdEstimate e = wb::estimate_cfd(cfg.cfd);
      std::cout << "valid: 2D flow at Re " << cfg.cfd.reynolds_number << ", "
                << cfg.cfd.flow.cells[0] << " x " << cfg.cfd.flow.cells[1]
                << " cells (h = " << cfg.cfd.flow.h_m << " m), " << cfg.cfd.bodies.size()
                << (cfg.cfd.bodies.size() == 1 ? " body" : " bodies") << ", about " << e.steps
                << " steps (" << e.cell_steps << " cell steps, about " << e.seconds << " s on "
                << cfg.cfd.flow.threads << (cfg.cfd.flow.threads == 1 ? " thread" : " threads")
                << ", " << e.bytes() / 1048576.0 << " MiB)\n";
      return 0;
    }
    if (cmd == "validate") {
      std::cout << "valid: " << cfg.insect.wing.blades.size() << " blades, "
                << cfg.sim.steps_per_cycle << " steps per cycle, ";
      if (cfg.flight.enabled) {
        const auto &f = cfg.flight;
        std::cout << (f.trim_first ? "trim, then " : "no trim, then ")
                  << (f.analysis == wb::FlightConfig::Analysis::kTrim ? "the trimmed state"
                      : f.analysis == wb::FlightConfig::Analysis::kStability
                          ? "stability derivatives, A, B and modes"
                          : std::to_string(f.cycles) + " wingbeats of " +
                                (f.six_dof ? "six-degree-of-freedom" : "longitudinal") +
                                " free flight")
                  << " (" << f.samples_per_cycle << " samples per cycle average)\n";
      } else if (cfg.control.enabled) {
        static const char *kinds[] = {"eigen-analysis and stability map", "delay map",
                                      "delayed response", "gain fit", "passive coefficients"};
        std::cout << "seed 003 pitch model: " << kinds[static_cast<int>(cfg.control.analysis)]
                  << (cfg.control.passive_measured ? ", passive coefficients measured" : "")
                  << "\n";
      } else if (cfg.hinge.enabled)
        std::cout << "passive feathering hinge until periodic (" << cfg.hinge.min_cycles << " to "
                  << cfg.hinge.max_cycles << " cycles)"
                  << (cfg.disturbance.enabled
                          ? ", then " + std::to_string(cfg.disturbance.cycles) + " disturbed cycles"
                          : std::string())
                  << "\n";
      else if (cfg.chordwise.enabled)
        std::cout << "chordwise beam until the passive pitch is periodic ("
                  << cfg.chordwise.min_cycles << " to " << cfg.chordwise.max_cycles << " cycles)\n";
      else
        std::cout << cfg.sim.cycles << (cfg.sim.cycles == 1 ? " cycle" : " cycles")
                  << (cfg.bending.enabled ? ", then the spanwise bending analysis" : "") << "\n";
      return 0;
    }
    if (out_dir.empty()) {
      std::cerr << "wingbeat: run needs --out DIR\n";
      return usage(std::cerr, 64);
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    wb::RunControl control;
    control.stop = &g_stop;
    if (progress_fd > 0)
      control.progress = [progress_fd](double fraction, const std::string &message) {
        // one line per report: "fraction<TAB>message" (read by the server's child executor)
        char buf[256];
        const int n = std::snprintf(buf, sizeof buf, "%.4f\t%.200s\n", fraction, message.c_str());
        if (n > 0 && ::write(progress_fd, buf, static_cast<std::size_t>(std::min(n, 255))) < 0) {
        }
      };
    const wb::RunResult res = wb::run_spec(cfg, control);
    if (res.status != wb::RunStatus::kSucceeded) {
      std::cerr << "wingbeat: run "
                << (res.status == wb::RunStatus::kCancelled ? "cancelled" : "failed") << ": "
                << res.error << "\n";
      return 1;
    }
    wb::write_outputs(cfg, res, out_dir);
    if (!quiet) {
      wb::print_summary(cfg, res, std::cout);
      std::cout << "  wrote " << (out_dir / "result.json").string()
                << (cfg.sim.csv ? " and timeseries.csv" : "")
                << (res.artifacts.empty()
                        ? std::string()
                        : " and " + std::to_string(res.artifacts.size()) + " field files")
                << "\n";
    }
    return 0;
  } catch (const wb::SimError &e) {
    return report(e);
  } catch (const std::exception &e) {
    std::cerr << "wingbeat: internal error: " << e.what() << "\n";
    return 1;
  }
}
