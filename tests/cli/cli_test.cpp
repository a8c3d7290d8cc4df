// The `wingbeat` command: exit codes, messages with JSON pointers, outputs.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <string>
#include <sys/wait.h>

namespace {

struct Out {
  int code;
  std::string text; // stdout and stderr
};

Out sh(const std::string &args) {
  const std::string cmd = std::string(WB_CLI_PATH) + " " + args + " 2>&1";
  FILE *p = popen(cmd.c_str(), "r");
  Out o{-1, ""};
  if (!p)
    return o;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p))
    o.text += buf.data();
  const int st = pclose(p);
  o.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

std::filesystem::path tmpdir(const char *name) {
  auto d = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(Cli, ListsPresets) {
  const Out o = sh("presets");
  EXPECT_EQ(o.code, 0);
  for (const char *id :
       {"blowfly-lehmann", "hawkmoth-forward-0.0", "hawkmoth-forward-5.0", "hawkmoth-hover-pitch",
        "fruitfly-flexible-hover", "drosophila-engels", "musca-engels", "calliphora-engels"})
    EXPECT_NE(o.text.find(id), std::string::npos) << id;
}

TEST(Cli, RunWritesResultAndCsv) {
  const auto d = tmpdir("wb_cli_run");
  const Out o =
      sh("run --preset blowfly-lehmann --set /simulation/steps_per_cycle=100 --out " + d.string());
  ASSERT_EQ(o.code, 0) << o.text;
  EXPECT_NE(o.text.find("mean vertical force"), std::string::npos);
  std::ifstream f(d / "result.json");
  const auto doc = nlohmann::json::parse(f);
  EXPECT_EQ(doc["status"], "succeeded");
  EXPECT_EQ(doc["summary"]["steps_per_cycle"], 100);
  EXPECT_TRUE(std::filesystem::exists(d / "timeseries.csv"));
  EXPECT_FALSE(std::filesystem::exists(d / "result.json.tmp"));
}

// PNG width and height from the IHDR chunk; {0, 0} when the file is not a PNG
std::pair<int, int> png_size(const std::filesystem::path &p) {
  std::ifstream f(p, std::ios::binary);
  std::string b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (b.size() < 24 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0)
    return {0, 0};
  auto be32 = [&](std::size_t at) {
    return int(static_cast<unsigned char>(b[at])) << 24 |
           int(static_cast<unsigned char>(b[at + 1])) << 16 |
           int(static_cast<unsigned char>(b[at + 2])) << 8 |
           int(static_cast<unsigned char>(b[at + 3]));
  };
  return {be32(16), be32(20)};
}

TEST(Cli, RenderWritesEveryPlotOfAResult) {
  const auto d = tmpdir("wb_cli_render");
  ASSERT_EQ(sh("run --preset blowfly-lehmann --set /simulation/blades=5 --set "
               "/simulation/steps_per_cycle=80 --quiet --out " +
               d.string())
                .code,
            0);
  const Out o = sh("render " + (d / "result.json").string() + " --out " + (d / "plots").string());
  ASSERT_EQ(o.code, 0) << o.text;
  for (const char *name : {"kinematics", "forces", "power", "stroke"}) {
    const auto png = d / "plots" / ("plot_" + std::string(name) + ".png");
    EXPECT_NE(o.text.find(png.string()), std::string::npos) << o.text;
    EXPECT_EQ(png_size(png), (std::pair{1200, 800})) << png;
  }
  // options: one plot, a size, cycles and quantities
  const Out one = sh("render " + (d / "result.json").string() + " --out " + (d / "one").string() +
                     " --plot kinematics --width 500 --height 300 --cycles 2 --quantities "
                     "phi_deg,eta_deg");
  ASSERT_EQ(one.code, 0) << one.text;
  EXPECT_EQ(png_size(d / "one" / "plot_kinematics.png"), (std::pair{500, 300}));
  EXPECT_FALSE(std::filesystem::exists(d / "one" / "plot_forces.png"));
  // same input, same bytes
  ASSERT_EQ(sh("render " + (d / "result.json").string() + " --out " + (d / "again").string() +
               " --plot kinematics --width 500 --height 300 --cycles 2 --quantities "
               "phi_deg,eta_deg")
                .code,
            0);
  std::ifstream a(d / "one" / "plot_kinematics.png", std::ios::binary),
      b(d / "again" / "plot_kinematics.png", std::ios::binary);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}),
            std::string(std::istreambuf_iterator<char>(b), {}));
}

TEST(Cli, RenderErrorsNamePointersAndExit2) {
  const auto d = tmpdir("wb_cli_render_bad");
  ASSERT_EQ(sh("run --preset blowfly-lehmann --set /simulation/blades=5 --set "
               "/simulation/steps_per_cycle=80 --quiet --out " +
               d.string())
                .code,
            0);
  const std::string res = (d / "result.json").string();
  Out o = sh("render " + res + " --out " + d.string() + " --quantities phi_deg,force_z_N");
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_NE(o.text.find("/quantities/1"), std::string::npos) << o.text;
  o = sh("render " + res + " --out " + d.string() + " --cycles 0");
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_NE(o.text.find("/cycles"), std::string::npos) << o.text;
  o = sh("render " + res + " --out " + d.string() + " --plot pie");
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_NE(o.text.find("/name"), std::string::npos) << o.text;
  o = sh("render " + res + " --out " + d.string() + " --width lots");
  EXPECT_EQ(o.code, 64) << o.text;
  o = sh("render " + (d / "missing.json").string() + " --out " + d.string());
  EXPECT_EQ(o.code, 2) << o.text;
  // a result without its time series has nothing to plot
  ASSERT_EQ(sh("run --preset blowfly-lehmann --set /simulation/blades=5 --set "
               "/simulation/steps_per_cycle=80 --set /output/time_series=false --quiet --out " +
               (d / "nots").string())
                .code,
            0);
  o = sh("render " + (d / "nots" / "result.json").string() + " --out " + d.string());
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_NE(o.text.find("/time_series"), std::string::npos) << o.text;
}

TEST(Cli, ValidatePrintsPointersAndExits2) {
  const auto d = tmpdir("wb_cli_bad");
  {
    std::ofstream f(d / "bad.json");
    f << R"({"preset": "blowfly-lehmann", "insect": {"body": {"mass_kg": -1}}, "kinematics": {"frequency_hz": 0, "colour": 1}})";
  }
  const Out o = sh("validate " + (d / "bad.json").string());
  EXPECT_EQ(o.code, 2) << o.text;
  EXPECT_NE(o.text.find("/insect/body/mass_kg"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("/kinematics/frequency_hz"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("colour"), std::string::npos) << o.text;
  // run refuses the same spec and writes nothing
  const Out r = sh("run " + (d / "bad.json").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_FALSE(std::filesystem::exists(d / "out" / "result.json"));
}

TEST(Cli, UnreadableAndMalformedFilesExit2) {
  EXPECT_EQ(sh("validate /nonexistent/spec.json").code, 2);
  const auto d = tmpdir("wb_cli_malformed");
  {
    std::ofstream f(d / "x.json");
    f << "{not json";
  }
  const Out o = sh("validate " + (d / "x.json").string());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.text.find("not valid JSON"), std::string::npos) << o.text;
}

TEST(Cli, ValidSpecValidates) {
  const Out o = sh("validate --preset hawkmoth-forward-2.1 --set /simulation/blades=30");
  EXPECT_EQ(o.code, 0) << o.text;
  EXPECT_NE(o.text.find("30 blades"), std::string::npos);
}

TEST(Cli, BadCommandLineIsUsage) {
  EXPECT_EQ(sh("").code, 64);
  EXPECT_EQ(sh("fly").code, 64);
  EXPECT_EQ(sh("run --preset blowfly-lehmann").code, 64); // no --out
}

} // namespace
