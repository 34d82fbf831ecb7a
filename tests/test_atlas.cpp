// Tests of make_atlas, the whole pipeline as one library call: the tools' result without a tool.

#include <doctest/doctest.h>

#include "checks.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "diskify/atlas.hpp"
#include "diskify/error.hpp"
#include "fixtures.hpp"

namespace {

using diskify::AtlasOptions;
using diskify::AtlasResult;
using diskify::Pipeline;

std::vector<std::string> stage_names(const AtlasResult& r) {
  std::vector<std::string> names;
  for (const auto& [name, seconds] : r.seconds) names.push_back(name);
  return names;
}

}  // namespace

TEST_CASE("atlas: both pipelines give disk charts packed into the unit square") {
  const diskify::Soup soup = fixtures::torus();
  for (Pipeline pipeline : {Pipeline::segment, Pipeline::cut}) {
    CAPTURE(diskify::to_string(pipeline));
    AtlasOptions options;
    options.pipeline = pipeline;
    std::vector<std::string> progress;
    options.progress = [&](const std::string& stage) { progress.push_back(stage); };
    AtlasResult r;
    diskify::make_atlas(soup, options, r);
    diskify::Mesh& mesh = r.repaired.mesh;
    const std::size_t charts =
        pipeline == Pipeline::segment ? r.segmentation.regions : r.cut.components;
    CHECK(charts >= 1);
    CHECK(checks::check_disk_partition(mesh, checks::labels(mesh)) == static_cast<int>(charts));
    auto uv = diskify::halfedge_uv(mesh);
    for (auto h : mesh.halfedges()) {
      if (mesh.is_boundary(h)) continue;
      CHECK(uv[h][0] >= 0.0);
      CHECK(uv[h][0] <= 1.0);
      CHECK(uv[h][1] >= 0.0);
      CHECK(uv[h][1] <= 1.0);
    }
    CHECK(r.parameterization.flipped_triangles == 0);
    CHECK(r.packing.utilization > 0.3);
    const std::vector<std::string> names = stage_names(r);
    REQUIRE(!names.empty());
    CHECK(names.front() == "repair");
    CHECK(names.back() == "pack");
    CHECK(progress.front() == "repair");
    CHECK(progress.back() == "pack");
    if (pipeline == Pipeline::cut) CHECK(r.cut.components == 1);
    const diskify::UvMesh out = diskify::atlas_uv_mesh(soup, r);
    CHECK(out.triangles.size() == soup.n_faces());
  }
}

TEST_CASE("atlas: unwrap = false stops after the segmentation") {
  AtlasOptions options;
  options.unwrap = false;
  AtlasResult r;
  diskify::make_atlas(fixtures::icosphere(2), options, r);
  const std::vector<std::string> names = stage_names(r);
  CHECK(names.back() == "smooth");
  CHECK(r.segmentation.regions >= 2);
  CHECK(r.packing.charts == 0);
}

TEST_CASE("atlas: pipeline names") {
  CHECK(diskify::parse_pipeline("segment") == Pipeline::segment);
  CHECK(diskify::parse_pipeline("cut") == Pipeline::cut);
  CHECK(std::string(diskify::to_string(Pipeline::cut)) == "cut");
  checks::expect_error([] { diskify::parse_pipeline("slice"); }, diskify::ErrorCode::invalid_option,
                       "unknown pipeline 'slice'");
}

TEST_CASE("atlas: a bad pack-split option is an error, not a grid fallback") {
  AtlasOptions options;
  options.pack_split.target = 2.0;
  AtlasResult r;
  checks::expect_error([&] { diskify::make_atlas(fixtures::icosphere(2), options, r); },
                       diskify::ErrorCode::invalid_option, "pack split target");
  CHECK(r.pack_fallback.empty());
}
