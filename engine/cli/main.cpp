// wingbeat: the command line of the engine.
//   wingbeat presets                         list presets with their names
//   wingbeat validate SPEC [--set P=V ...]   print every schema and physics problem, exit 2
//   wingbeat run SPEC|--preset ID [--set /json/pointer=value ...] --out DIR [--quiet]
//   wingbeat render RESULT.json --out DIR [--plot NAME ...] [--width PX] [--height PX]
//                   [--cycles N] [--quantities a,b,...]   plots of a result as PNG files
// Exit codes: 0 success, 1 run failed (numerical) or cancelled, 2 bad input or unreadable
// file, 64 bad command line.
#include "report/run_plots.hpp"
#include "study/result_io.hpp"
#include "study/run.hpp"
#include "study/spec.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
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
         "[--quiet] [--progress-fd FD]\n"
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

int whole(const std::string &flag, const std::string &v) {
  char *end = nullptr;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || n < 0 || n > 100000) {
    std::cerr << "wingbeat: " << flag << " needs a whole number, got '" << v << "'\n";
    std::exit(usage(std::cerr, 64));
  }
  return int(n);
}

// wingbeat render: the plots of a result document as plot_<name>.png in --out (by default
// every plot that fits the result; report/run_plots.hpp), one line per file written
int render_command(int argc, char **argv) {
  std::filesystem::path input, out_dir;
  std::vector<std::string> names;
  wb::report::PlotOptions opt;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "wingbeat: " << a << " needs a value\n";
        std::exit(usage(std::cerr, 64));
      }
      return argv[++i];
    };
    if (a == "--out")
      out_dir = next();
    else if (a == "--plot")
      names.push_back(next());
    else if (a == "--width")
      opt.width_px = whole(a, next());
    else if (a == "--height")
      opt.height_px = whole(a, next());
    else if (a == "--cycles")
      opt.cycles = whole(a, next());
    else if (a == "--quantities") {
      const std::string v = next();
      std::size_t at = 0;
      while (at <= v.size()) {
        const std::size_t comma = std::min(v.find(',', at), v.size());
        if (comma > at)
          opt.quantities.push_back(v.substr(at, comma - at));
        at = comma + 1;
      }
    } else if (!a.empty() && a[0] != '-' && input.empty())
      input = a;
    else {
      std::cerr << "wingbeat: unexpected argument '" << a << "'\n";
      return usage(std::cerr, 64);
    }
  }
  if (input.empty() || out_dir.empty()) {
    std::cerr << "wingbeat: render needs RESULT.json and --out DIR\n";
    return usage(std::cerr, 64);
  }
  const wb::Json result = wb::read_json_file(input);
  wb::report::check_options(opt);
  if (names.empty())
    for (const auto &p : wb::report::run_plot_catalog(result))
      names.push_back(p.name);
  if (names.empty())
    throw wb::SimError(wb::ErrorKind::kInvalidInput, "/time_series",
                       input.string() + " has no time series to plot (run with "
                                        "output.time_series on)");
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  for (const auto &name : names) {
    const std::string bytes = wb::report::png(wb::report::run_figure(result, name, opt));
    const auto path = out_dir / ("plot_" + name + ".png");
    std::ofstream f(path, std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size()));
    if (!f.flush())
      throw wb::SimError(wb::ErrorKind::kIo, "", "cannot write " + path.string());
    std::cout << path.string() << "\t" << bytes.size() << " bytes\n";
  }
  return 0;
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
    if (cmd == "render") {
      wb::report::prepare_rendering();
      return render_command(argc, argv);
    }
    if (cmd != "validate" && cmd != "run")
      return usage(std::cerr, 64);

    wb::Json spec;
    std::filesystem::path base_dir = ".", out_dir;
    std::vector<std::string> sets;
    bool have_spec = false, quiet = false;
    int progress_fd = -1;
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
    if (cmd == "validate") {
      std::cout << "valid: " << cfg.insect.wing.blades.size() << " blades, "
                << cfg.sim.steps_per_cycle << " steps per cycle, " << cfg.sim.cycles << " cycles\n";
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
    const wb::RunResult res = wb::run_quasi_steady(cfg, control);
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
                << (cfg.sim.csv ? " and timeseries.csv" : "") << "\n";
    }
    return 0;
  } catch (const wb::SimError &e) {
    return report(e);
  } catch (const std::exception &e) {
    std::cerr << "wingbeat: internal error: " << e.what() << "\n";
    return 1;
  }
}
