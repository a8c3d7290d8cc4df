// wingbeat-render: the plots of a result document as PNG files (`wingbeat render` runs this
// program). A separate executable because it links the renderer (OSMesa with Mesa's LLVM,
// FreeType, libpng), which `wingbeat run` does not need.
//   wingbeat render RESULT.json --out DIR [--plot NAME ...] [--width PX] [--height PX]
//                   [--cycles N] [--quantities a,b,...]
// Exit codes: 0 ok, 2 invalid input or unwritable output, 64 bad command line.
#include "report/run_plots.hpp"
#include "study/spec.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace {

int usage(std::ostream &out, int code) {
  out << "usage: wingbeat render RESULT.json --out DIR [--plot NAME ...] [--width PX] "
         "[--height PX]\n"
         "                       [--cycles N] [--quantities a,b,...]\n"
         "plots: kinematics, forces, power, stroke (default: every plot that fits the result)\n"
         "Exit codes: 0 ok, 2 invalid input, 64 usage.\n";
  return code;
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
  for (int i = 1; i < argc; ++i) {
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
  wb::report::prepare_rendering(); // LP_NUM_THREADS before anything starts a thread
  if (argc >= 2 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help"))
    return usage(std::cout, 0);
  try {
    return render_command(argc, argv);
  } catch (const wb::SimError &e) {
    std::cerr << "wingbeat render: "
              << (e.kind() == wb::ErrorKind::kIo ? "input/output error" : "invalid input") << ":\n";
    for (const auto &p : e.problems())
      std::cerr << "  " << (p.pointer.empty() ? "(document)" : p.pointer) << ": " << p.message
                << "\n";
    return 2;
  } catch (const std::exception &e) {
    std::cerr << "wingbeat render: internal error: " << e.what() << "\n";
    return 1;
  }
}
