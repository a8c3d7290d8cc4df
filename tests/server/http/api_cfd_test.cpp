// HTTP tests of CFD runs (docs/API.md "CFD runs") against the real server: the coarse cylinder
// preset shortened to a few convective units, its result with the `analysis` member, its
// plots, and its field files as binary artifacts, in a worker thread and in a child process
// (`wingbeat run`); specs that do not fit and runs above the limits are 422 with a pointer.
#include "http_support.hpp"
#include "support/common.hpp"

namespace wbtest::api::cfd {
namespace {

class ApiCfd : public SharedServerTest {};

json short_cylinder() {
  return {{"preset", "cylinder-re100-coarse"},
          {"cfd", {{"duration_s", 2}, {"output_times_s", {1, 2}}}}};
}

// a CFD run's result, plots and field artifacts, whichever executor ran it
void expect_complete_cfd_run(Client &c, std::int64_t id) {
  const json view = wait_terminal(c, id);
  ASSERT_EQ(view.value("status", ""), "succeeded") << view.dump().substr(0, 600);
  const Reply res = c.get(run_path(id) + "/result");
  ASSERT_EQ(res.status, 200) << res.body.substr(0, 300);
  const json doc = res.doc();
  EXPECT_EQ(doc["analysis"]["kind"], "cfd");
  EXPECT_GT(doc["summary"].value("drag_coefficient_mean", 0.0), 0.5) << doc["summary"].dump();
  EXPECT_EQ(doc["summary"].value("cells", 0.0), 128.0 * 96.0);
  ASSERT_EQ(doc["artifacts"].size(), 2u) << doc.dump().substr(0, 400);

  // the field files are artifacts of the run
  std::map<std::string, json> artifacts;
  for (const auto &a : c.get(run_path(id) + "/artifacts").doc().value("artifacts", json::array()))
    artifacts[a.value("name", "")] = a;
  for (const char *name : {"field_t0001.000.wbf", "field_t0002.000.wbf"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(artifacts.count(name));
    EXPECT_EQ(artifacts[name].value("media_type", ""), "application/octet-stream");
    const Reply f = c.get(run_path(id) + "/artifacts/" + name);
    EXPECT_EQ(f.status, 200);
    EXPECT_EQ(f.media_type(), "application/octet-stream");
    EXPECT_EQ(f.body.substr(0, 8), "WBFIELD1");
    EXPECT_EQ(f.body.size(), 96u + 4u * (16u + 4u * 128u * 96u));
  }

  // the plots: stored artifacts, and rendered on request at another size
  std::set<std::string> plots;
  for (const auto &p : c.get(run_path(id) + "/plots").doc().value("plots", json::array()))
    plots.insert(p.value("name", ""));
  EXPECT_EQ(plots, (std::set<std::string>{"force_coefficients", "vorticity"}));
  for (const char *name : {"force_coefficients", "vorticity"}) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(artifacts.count("plot_" + std::string(name) + ".png"));
    const Reply p = c.get(run_path(id) + "/plots/" + name + ".png?width=500&height=350");
    EXPECT_EQ(p.status, 200) << p.body.substr(0, 300);
    EXPECT_TRUE(is_png(p.body));
  }
}

TEST_F(ApiCfd, CylinderRunHasItsResultPlotsAndFieldFiles) {
  Client c = client();
  const std::int64_t id = submit(c, short_cylinder());
  ASSERT_GT(id, 0);
  expect_complete_cfd_run(c, id);
}

TEST_F(ApiCfd, SpecsThatDoNotFitAre422AtTheirMember) {
  Client c = client();
  // two sponge layers wider than the domain
  json wide = short_cylinder();
  wide["cfd"]["sponge_width_m"] = 7;
  expect_problem(c.post("/v1/runs", wide), 422, "/cfd/sponge_width_m");
  // a body outside the flow region, inside an envelope
  json outside = {{"preset", "cylinder-re100-coarse"},
                  {"cfd",
                   {{"bodies",
                     {{{"name", "cylinder"},
                       {"shape", {{"type", "circle"}, {"diameter_m", 1}}},
                       {"position_m", {0, 5.9}}}}}}}};
  expect_problem(c.post("/v1/runs", json{{"spec", outside}}), 422, "/spec/cfd/bodies/0/position_m");
  // a shape type the schema does not know
  json square = outside;
  square["cfd"]["bodies"][0]["shape"]["type"] = "square";
  expect_problem(c.post("/v1/runs", square), 422, "/cfd/bodies/0/shape/type");
  // a run above the server's work limit names /cfd and its cell steps
  json longer = short_cylinder();
  longer["cfd"]["duration_s"] = 1e5;
  longer["cfd"]["output_times_s"] = json::array();
  longer["cfd"]["sample_interval_s"] = 10;
  const Reply r = c.post("/v1/runs", longer);
  expect_problem(r, 422, "/cfd/duration_s");
  EXPECT_NE(r.body.find("cell steps"), std::string::npos) << r.body.substr(0, 600);
}

// the child-process executor (`wingbeat run` under the server's limits) hands the field files
// over too
TEST(ApiCfdChild, FieldFilesComeBackFromAChildProcess) {
  TempDir dir("wb-http-cfd-child");
  ServerProcess server(dir.path / "data", {"--workers", "1", "--child-threshold", "0"});
  Client c(server.port());
  const std::int64_t id = submit(c, short_cylinder());
  ASSERT_GT(id, 0);
  expect_complete_cfd_run(c, id);
}

} // namespace
} // namespace wbtest::api::cfd
