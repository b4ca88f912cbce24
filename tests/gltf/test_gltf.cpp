// glTF loading: a Khronos sample model, scenes written here with tinygltf's writer (as .gltf and
// .glb) and read back, and malformed files.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <rayprobe/scene/gltf.hpp>
#include <rayprobe/scene/spd/spd.hpp>

namespace {

namespace sc = rayprobe::scene;
using sc::vec3;

std::string data_path(const std::string& name) {
  return std::string(RAYPROBE_TEST_DATA) + "/gltf/" + name;
}
std::string out_path(const std::string& name) {
  return std::string(RAYPROBE_TEST_OUT) + "/gltf_" + name;
}

/// Collects the warnings read_gltf reports.
struct warnings {
  std::vector<std::string> list;
  sc::gltf_warning_handler handler() {
    return [this](const std::string& w) { list.push_back(w); };
  }
  bool contains(const std::string& needle) const {
    for (const auto& w : list)
      if (w.find(needle) != std::string::npos) return true;
    return false;
  }
};

const std::vector<vec3>& vertices_of(const sc::object& o) {
  if (const auto* p = std::get_if<sc::patch>(&o.geometry)) return p->vertices;
  return std::get<sc::polygon>(o.geometry).vertices;
}

vec3 geometric_normal(const sc::object& o) {
  const auto& v = vertices_of(o);
  return glm::cross(v[1] - v[0], v[2] - v[0]);
}

bool near(const vec3& a, const vec3& b, double eps = 1e-6) { return glm::length(a - b) <= eps; }

/// Builds a glTF model in memory, one buffer, float positions and normals, uint16 indices.
struct model_builder {
  tinygltf::Model m;

  model_builder() {
    m.asset.version = "2.0";
    m.asset.generator = "rayprobe tests";
    m.buffers.emplace_back();
  }
  int add_view(const void* data, std::size_t bytes, int target) {
    auto& buf = m.buffers[0].data;
    while (buf.size() % 4 != 0) buf.push_back(0);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = buf.size();
    bv.byteLength = bytes;
    bv.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    m.bufferViews.push_back(bv);
    return static_cast<int>(m.bufferViews.size() - 1);
  }
  int add_accessor(int view, int component_type, std::size_t count, int type) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = component_type;
    a.count = count;
    a.type = type;
    m.accessors.push_back(a);
    return static_cast<int>(m.accessors.size() - 1);
  }
  int add_vec3(const std::vector<vec3>& v) {
    std::vector<float> f;
    for (const vec3& p : v) {
      f.push_back(static_cast<float>(p.x));
      f.push_back(static_cast<float>(p.y));
      f.push_back(static_cast<float>(p.z));
    }
    const int view = add_view(f.data(), f.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    const int acc = add_accessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, v.size(), TINYGLTF_TYPE_VEC3);
    if (!v.empty()) {
      vec3 lo = v[0], hi = v[0];
      for (const vec3& p : v) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      m.accessors.back().minValues = {lo.x, lo.y, lo.z};
      m.accessors.back().maxValues = {hi.x, hi.y, hi.z};
    }
    return acc;
  }
  int add_indices(const std::vector<std::uint16_t>& idx) {
    const int view = add_view(idx.data(), idx.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    return add_accessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, idx.size(),
                        TINYGLTF_TYPE_SCALAR);
  }
  tinygltf::Primitive primitive(const std::vector<vec3>& pos, const std::vector<vec3>& nrm,
                                const std::vector<std::uint16_t>& idx,
                                int mode = TINYGLTF_MODE_TRIANGLES, int material = -1) {
    tinygltf::Primitive p;
    p.attributes["POSITION"] = add_vec3(pos);
    if (!nrm.empty()) p.attributes["NORMAL"] = add_vec3(nrm);
    if (!idx.empty()) p.indices = add_indices(idx);
    p.mode = mode;
    p.material = material;
    return p;
  }
  int add_mesh(std::vector<tinygltf::Primitive> prims, const std::string& name = "") {
    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives = std::move(prims);
    m.meshes.push_back(mesh);
    return static_cast<int>(m.meshes.size() - 1);
  }
  int add_node(const tinygltf::Node& n) {
    m.nodes.push_back(n);
    return static_cast<int>(m.nodes.size() - 1);
  }
  void set_scene(const std::vector<int>& roots) {
    tinygltf::Scene s;
    s.nodes = roots;
    m.scenes = {s};
    m.defaultScene = 0;
  }
  std::string write(const std::string& name, bool binary) {
    const std::string path = out_path(name);
    tinygltf::TinyGLTF writer;
    REQUIRE(writer.WriteGltfSceneToFile(&m, path, true, true, true, binary));
    return path;
  }
};

tinygltf::Node mesh_node(int mesh) {
  tinygltf::Node n;
  n.mesh = mesh;
  return n;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

}  // namespace

TEST_CASE("gltf: Khronos sample Box (CC BY 4.0) loads as 12 smooth triangles", "[gltf]") {
  warnings w;
  const sc::scene s = sc::read_gltf(data_path("Box.gltf"), w.handler());
  CHECK(w.list.empty());
  REQUIRE(s.objects.size() == 12);
  vec3 lo(1e30), hi(-1e30);
  for (const sc::object& o : s.objects) {
    REQUIRE(o.kind() == sc::shape_kind::patch);
    const auto& p = std::get<sc::patch>(o.geometry);
    REQUIRE(p.vertices.size() == 3);
    REQUIRE(p.normals.size() == 3);
    const vec3 centroid = (p.vertices[0] + p.vertices[1] + p.vertices[2]) / 3.0;
    for (int k = 0; k < 3; ++k) {
      lo = glm::min(lo, p.vertices[k]);
      hi = glm::max(hi, p.vertices[k]);
      CHECK(glm::length(p.normals[k]) == Approx(1.0));
      CHECK(glm::dot(p.normals[k], centroid) > 0.0);  // outward: the cube is centred at 0
    }
    // counter-clockwise winding: the geometric normal agrees with the vertex normals
    CHECK(glm::dot(geometric_normal(o), p.normals[0]) > 0.0);
  }
  CHECK(near(lo, vec3(-0.5)));
  CHECK(near(hi, vec3(0.5)));
  REQUIRE(s.materials.size() == 1);
  CHECK(near(s.materials[0].color, vec3(0.8, 0, 0)));
  CHECK(s.materials[0].kd == Approx(0.5));  // metallic defaults to 1
  CHECK(s.materials[0].ks == Approx(1.0));
  CHECK(s.materials[0].t == 0.0);
  // no camera: look at the box centre from (1,1,1), bounding sphere touching a 45° cone
  CHECK(near(s.camera.at, vec3(0)));
  const double r = std::sqrt(3.0) / 2.0;
  CHECK(glm::length(s.camera.from) == Approx(r / std::sin(glm::radians(22.5))));
  CHECK(near(glm::normalize(s.camera.from), glm::normalize(vec3(1, 1, 1))));
  CHECK(s.camera.angle == 45.0);
  REQUIRE(s.lights.size() == 1);  // the default light
  CHECK(near(s.lights[0].position, s.camera.from + vec3(0, r, 0)));
}

TEST_CASE("gltf: node transforms (TRS and matrix) survive a write and read as .gltf and .glb",
          "[gltf]") {
  model_builder b;
  const std::vector<vec3> quad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const std::vector<vec3> up(4, vec3(0, 0, 1));
  const int mesh = b.add_mesh({b.primitive(quad, up, {0, 1, 2, 0, 2, 3})}, "quad");
  tinygltf::Node child = mesh_node(mesh);
  child.matrix = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1};  // translate (0,0,5)
  const int child_index = b.add_node(child);
  tinygltf::Node parent = mesh_node(mesh);
  parent.translation = {10, 0, 0};
  parent.rotation = {0, 0, std::sin(glm::quarter_pi<double>()),
                     std::cos(glm::quarter_pi<double>())};  // 90° about +z
  parent.scale = {2, 2, 2};
  parent.children = {child_index};
  b.set_scene({b.add_node(parent)});

  // parent: p ↦ (10 − 2y, 2x, 2z); child: p ↦ parent(p + (0,0,5))
  const auto f_parent = [](const vec3& p) { return vec3(10 - 2 * p.y, 2 * p.x, 2 * p.z); };
  const auto f_child = [&](const vec3& p) { return f_parent(p + vec3(0, 0, 5)); };
  const int tri[2][3] = {{0, 1, 2}, {0, 2, 3}};

  for (const bool binary : {false, true}) {
    INFO((binary ? ".glb" : ".gltf"));
    const std::string path = b.write(binary ? "transforms.glb" : "transforms.gltf", binary);
    warnings w;
    const sc::scene s = sc::read_gltf(path, w.handler());
    CHECK(w.list.empty());
    REQUIRE(s.objects.size() == 4);
    for (std::size_t t = 0; t < 4; ++t) {
      const auto& p = std::get<sc::patch>(s.objects[t].geometry);
      for (int k = 0; k < 3; ++k) {
        const vec3 local = quad[static_cast<std::size_t>(tri[t % 2][k])];
        CHECK(near(p.vertices[static_cast<std::size_t>(k)],
                   t < 2 ? f_parent(local) : f_child(local)));
        CHECK(near(p.normals[static_cast<std::size_t>(k)], vec3(0, 0, 1)));
      }
    }
  }
}

TEST_CASE("gltf: strips, fans, unindexed lists, mirrored nodes, points and degenerate triangles",
          "[gltf]") {
  model_builder b;
  const std::vector<vec3> strip = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  const std::vector<vec3> fan = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 1, 0}};
  const std::vector<vec3> list = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0},   // a triangle
                                  {0, 0, 0}, {1, 1, 0}, {2, 2, 0}};  // collinear: zero area
  const int mesh =
      b.add_mesh({b.primitive(strip, {}, {}, TINYGLTF_MODE_TRIANGLE_STRIP),
                  b.primitive(fan, {}, {0, 1, 2, 3, 4}, TINYGLTF_MODE_TRIANGLE_FAN),
                  b.primitive(list, {}, {}), b.primitive(list, {}, {}, TINYGLTF_MODE_POINTS)},
                 "modes");
  tinygltf::Node mirror = mesh_node(mesh);
  mirror.scale = {-1, 1, 1};
  b.set_scene({b.add_node(mesh_node(mesh)), b.add_node(mirror)});
  const std::string path = b.write("modes.gltf", false);

  warnings w;
  const sc::scene s = sc::read_gltf(path, w.handler());
  // per instance: 2 (strip) + 3 (fan) + 1 (list; the collinear one skipped) = 6
  REQUIRE(s.objects.size() == 12);
  for (const sc::object& o : s.objects) {
    CHECK(o.kind() == sc::shape_kind::polygon);
    CHECK(geometric_normal(o).z > 0.0);  // front faces stay counter-clockwise, mirrored or not
  }
  CHECK(w.contains("POINTS skipped"));
  CHECK(w.contains("mesh 'modes' (0) primitive 3"));
  CHECK(w.contains("skipped 2 degenerate triangles"));
  CHECK(w.contains(path));
  CHECK(w.contains("[rayprobe.gltf]"));
}

namespace {

/// Makes accessor `acc` sparse: elements `at` replaced by `values`.
void make_sparse(model_builder& b, int acc, const std::vector<std::uint16_t>& at,
                 const std::vector<vec3>& values) {
  std::vector<float> f;
  for (const vec3& p : values) f.insert(f.end(), {float(p.x), float(p.y), float(p.z)});
  tinygltf::Accessor& a = b.m.accessors[static_cast<std::size_t>(acc)];
  a.sparse.isSparse = true;
  a.sparse.count = static_cast<int>(at.size());
  a.sparse.indices.bufferView = b.add_view(at.data(), at.size() * 2, 0);
  a.sparse.indices.byteOffset = 0;
  a.sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  a.sparse.values.bufferView = b.add_view(f.data(), f.size() * 4, 0);
  a.sparse.values.byteOffset = 0;
}

}  // namespace

TEST_CASE("gltf: sparse accessors, over a buffer view or over zeros", "[gltf]") {
  model_builder b;
  // base vertex 2 is (5,5,0), collinear with the others; the sparse part moves it to (0,1,0)
  tinygltf::Primitive over_view = b.primitive({{0, 0, 0}, {1, 0, 0}, {5, 5, 0}}, {}, {});
  make_sparse(b, over_view.attributes["POSITION"], {2}, {{0, 1, 0}});
  // no buffer view: all zeros, then every element given sparsely
  tinygltf::Primitive over_zeros = b.primitive({{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}, {}, {});
  const int z = over_zeros.attributes["POSITION"];
  b.m.accessors[static_cast<std::size_t>(z)].bufferView = -1;
  make_sparse(b, z, {1, 2}, {{0, 0, 2}, {0, 2, 0}});
  b.set_scene({b.add_node(mesh_node(b.add_mesh({over_view, over_zeros}, "sparse")))});

  for (const bool binary : {false, true}) {
    warnings w;
    const sc::scene s =
        sc::read_gltf(b.write(binary ? "sparse.glb" : "sparse.gltf", binary), w.handler());
    CHECK(w.list.empty());
    REQUIRE(s.objects.size() == 2);
    CHECK(near(vertices_of(s.objects[0])[2], vec3(0, 1, 0)));
    CHECK(near(vertices_of(s.objects[1])[0], vec3(0, 0, 0)));
    CHECK(near(vertices_of(s.objects[1])[1], vec3(0, 0, 2)));
    CHECK(near(vertices_of(s.objects[1])[2], vec3(0, 2, 0)));
  }

  SECTION("a sparse index out of range is an error") {
    const std::uint8_t bad[2] = {1, 9};  // as bytes now; 9 is past the 3 elements
    auto& sparse = b.m.accessors[static_cast<std::size_t>(z)].sparse;
    sparse.indices.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
    sparse.indices.bufferView = b.add_view(bad, 2, 0);
    const std::string path = b.write("sparse_bad.gltf", false);
    REQUIRE_THROWS_WITH(sc::read_gltf(path),
                        Catch::Matchers::Contains("mesh 'sparse' (0) primitive 1 POSITION") &&
                            Catch::Matchers::Contains("index 9 is out of range (3 elements)"));
  }
}

TEST_CASE("gltf: materials map to kd, ks, shine, t and ior", "[gltf]") {
  model_builder b;
  tinygltf::Material glass;
  glass.pbrMetallicRoughness.baseColorFactor = {0.2, 0.4, 0.6, 1.0};
  glass.pbrMetallicRoughness.metallicFactor = 0.5;
  glass.pbrMetallicRoughness.roughnessFactor = 0.5;
  tinygltf::Value::Object transmission;
  transmission["transmissionFactor"] = tinygltf::Value(0.75);
  glass.extensions["KHR_materials_transmission"] = tinygltf::Value(transmission);
  tinygltf::Material water;
  water.pbrMetallicRoughness.metallicFactor = 0.0;
  tinygltf::Value::Object ior;
  ior["ior"] = tinygltf::Value(1.33);
  water.extensions["KHR_materials_ior"] = tinygltf::Value(ior);
  b.m.materials = {glass, water};
  b.m.extensionsUsed = {"KHR_materials_transmission", "KHR_materials_ior"};
  const std::vector<vec3> tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const int mesh = b.add_mesh({b.primitive(tri, {}, {}, TINYGLTF_MODE_TRIANGLES, 0),
                               b.primitive(tri, {}, {}, TINYGLTF_MODE_TRIANGLES, 1),
                               b.primitive(tri, {}, {}, TINYGLTF_MODE_TRIANGLES, -1)});
  b.set_scene({b.add_node(mesh_node(mesh))});
  const sc::scene s = sc::read_gltf(b.write("materials.glb", true), warnings().handler());

  REQUIRE(s.objects.size() == 3);
  REQUIRE(s.materials.size() == 3);  // two from the file, glTF's default appended
  CHECK(s.objects[0].material == 0);
  CHECK(s.objects[1].material == 1);
  CHECK(s.objects[2].material == 2);
  const sc::material& g = s.materials[0];
  CHECK(near(g.color, vec3(0.2, 0.4, 0.6)));
  CHECK(g.kd == Approx(0.75));
  CHECK(g.ks == Approx(0.5));
  CHECK(g.shine == Approx(30.0));  // α = 0.25: 2/α² − 2
  CHECK(g.t == Approx(0.75));
  CHECK(g.ior == Approx(1.5));  // no KHR_materials_ior, transmitting
  const sc::material& wa = s.materials[1];
  CHECK(wa.kd == Approx(1.0));
  CHECK(wa.ks == 0.0);
  CHECK(wa.t == 0.0);
  CHECK(wa.ior == Approx(1.33));
  const sc::material& d = s.materials[2];
  CHECK(near(d.color, vec3(1)));
  CHECK(d.kd == Approx(0.5));
  CHECK(d.ks == Approx(1.0));
}

TEST_CASE("gltf: the first perspective camera and punctual lights", "[gltf]") {
  model_builder b;
  const std::vector<vec3> tri = {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}};
  const int mesh = b.add_mesh({b.primitive(tri, {}, {})});
  tinygltf::Camera ortho;
  ortho.type = "orthographic";
  ortho.orthographic.xmag = ortho.orthographic.ymag = 1;
  ortho.orthographic.znear = 0.1;
  ortho.orthographic.zfar = 100;
  tinygltf::Camera persp;
  persp.type = "perspective";
  persp.perspective.yfov = 0.8;
  persp.perspective.znear = 0.1;
  persp.perspective.aspectRatio = 1.0;
  b.m.cameras = {ortho, persp};
  tinygltf::Light point;
  point.type = "point";
  point.color = {1.0, 0.5, 0.25};
  tinygltf::Light sun;
  sun.type = "directional";
  b.m.lights = {point, sun};
  b.m.extensionsUsed = {"KHR_lights_punctual"};

  tinygltf::Node ortho_node;
  ortho_node.camera = 0;
  tinygltf::Node cam_node;
  cam_node.camera = 1;
  cam_node.translation = {0, 0, 10};
  tinygltf::Node cam2_node = cam_node;  // a later perspective camera is not used
  cam2_node.translation = {0, 0, 20};
  const auto light_node = [](int light, std::vector<double> t) {
    tinygltf::Node n;
    tinygltf::Value::Object o;
    o["light"] = tinygltf::Value(light);
    n.extensions["KHR_lights_punctual"] = tinygltf::Value(o);
    n.translation = std::move(t);
    return n;
  };
  b.set_scene({b.add_node(mesh_node(mesh)), b.add_node(ortho_node), b.add_node(cam_node),
               b.add_node(cam2_node), b.add_node(light_node(0, {1, 2, 3})),
               b.add_node(light_node(1, {}))});

  for (const bool binary : {false, true}) {
    warnings w;
    const sc::scene s =
        sc::read_gltf(b.write(binary ? "camera.glb" : "camera.gltf", binary), w.handler());
    CHECK(w.contains("not a perspective camera"));
    CHECK(w.contains("directional light 1"));
    CHECK(near(s.camera.from, vec3(0, 0, 10)));
    CHECK(near(glm::normalize(s.camera.at - s.camera.from), vec3(0, 0, -1)));
    CHECK(near(s.camera.up, vec3(0, 1, 0)));
    const double expected = glm::degrees(2.0 * std::atan(std::tan(0.4) * 511.0 / 512.0));
    CHECK(s.camera.angle == Approx(expected));
    CHECK(s.camera.hither == Approx(0.1));
    REQUIRE(s.lights.size() == 2);
    CHECK(near(s.lights[0].position, vec3(1, 2, 3)));
    CHECK(near(s.lights[0].color, vec3(1.0, 0.5, 0.25)));
    CHECK(s.lights[0].has_color);
    // the sun shines along −z: placed on the +z side, far away
    CHECK(s.lights[1].position.z > 10.0);
  }
}

TEST_CASE("gltf: malformed input is a clear error naming the file", "[gltf]") {
  using Catch::Matchers::Contains;

  SECTION("missing file") {
    const std::string path = out_path("does_not_exist.gltf");
    REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::io_error);
    REQUIRE_THROWS_WITH(sc::read_gltf(path), Contains(path) && Contains("[rayprobe.gltf]"));
  }
  SECTION("wrong JSON") {
    const std::string path = out_path("wrong.gltf");
    write_text(path, "{ \"asset\": { \"version\": \"2.0\" }, oops }");
    REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::parse_error);
    REQUIRE_THROWS_WITH(sc::read_gltf(path), Contains("[rayprobe.gltf] " + path + ":1:"));
    try {
      sc::read_gltf(path);
    } catch (const rayprobe::parse_error& e) {
      CHECK(e.where().line == 1);  // tinygltf's JSON position, when it gives one
      CHECK(e.where().column > 30);
    }
  }
  SECTION("truncated .gltf") {
    const std::string text = read_text(data_path("Box.gltf"));
    REQUIRE(text.size() > 1000);
    const std::string path = out_path("truncated.gltf");
    write_text(path, text.substr(0, text.size() / 2));
    REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::parse_error);
    REQUIRE_THROWS_WITH(sc::read_gltf(path), Contains(path));
  }

  model_builder b;
  const std::vector<vec3> tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  SECTION("truncated .glb") {
    b.set_scene({b.add_node(mesh_node(b.add_mesh({b.primitive(tri, {}, {0, 1, 2})})))});
    const std::string full = read_text(b.write("whole.glb", true));
    for (const std::size_t keep :
         {std::size_t(3), std::size_t(20), full.size() / 2, full.size() - 4}) {
      INFO("kept " << keep << " of " << full.size() << " bytes");
      const std::string path = out_path("truncated.glb");
      write_text(path, full.substr(0, keep));
      REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::parse_error);
      REQUIRE_THROWS_WITH(sc::read_gltf(path), Contains(path));
    }
  }
  SECTION("index out of range") {
    b.set_scene({b.add_node(mesh_node(b.add_mesh({b.primitive(tri, {}, {0, 1, 7})}, "bad")))});
    const std::string path = b.write("bad_index.gltf", false);
    REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::parse_error);
    REQUIRE_THROWS_WITH(sc::read_gltf(path), Contains("mesh 'bad' (0) primitive 0") &&
                                                 Contains("index 7") && Contains("out of range"));
  }
  SECTION("accessor longer than its buffer view") {
    tinygltf::Primitive p = b.primitive(tri, {}, {});
    b.m.accessors[static_cast<std::size_t>(p.attributes["POSITION"])].count = 1000;
    b.set_scene({b.add_node(mesh_node(b.add_mesh({p}, "long")))});
    const std::string path = b.write("long_accessor.gltf", false);
    REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::parse_error);
    REQUIRE_THROWS_WITH(sc::read_gltf(path),
                        Contains("mesh 'long' (0) primitive 0") && Contains("does not fit"));
    // a huge count in a small file is refused before anything is allocated for it
    b.m.accessors[static_cast<std::size_t>(p.attributes["POSITION"])].count = 4000000000u;
    const std::string huge = b.write("huge_accessor.gltf", false);
    REQUIRE_THROWS_WITH(sc::read_gltf(huge),
                        Contains("4000000000 elements") && Contains("does not fit"));
  }
  SECTION("buffer view longer than its buffer") {
    tinygltf::Primitive p = b.primitive(tri, {}, {});
    b.m.bufferViews[0].byteLength = 4096;
    b.set_scene({b.add_node(mesh_node(b.add_mesh({p})))});
    const std::string path = b.write("long_view.gltf", false);
    REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::parse_error);
    REQUIRE_THROWS_WITH(sc::read_gltf(path), Contains(path));
  }
  SECTION("external buffer: read beside the .gltf, missing is an error") {
    b.set_scene({b.add_node(mesh_node(b.add_mesh({b.primitive(tri, {}, {0, 1, 2})})))});
    b.m.buffers[0].uri = "gltf_external_data.bin";
    const std::string path = out_path("external.gltf");
    tinygltf::TinyGLTF writer;
    REQUIRE(writer.WriteGltfSceneToFile(&b.m, path, true, false, true, false));
    const std::string bin = out_path("external_data.bin");
    REQUIRE(read_text(bin).size() == b.m.buffers[0].data.size());
    CHECK(sc::read_gltf(path, warnings().handler()).objects.size() == 1);
    std::remove(bin.c_str());
    REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::parse_error);
    REQUIRE_THROWS_WITH(sc::read_gltf(path), Contains(path) && Contains("gltf_external_data.bin"));
  }
  SECTION("required extensions: compression refused, others warned about") {
    b.set_scene({b.add_node(mesh_node(b.add_mesh({b.primitive(tri, {}, {})})))});
    b.m.extensionsUsed = b.m.extensionsRequired = {"EXT_made_up"};
    warnings w;
    CHECK(sc::read_gltf(b.write("made_up.gltf", false), w.handler()).objects.size() == 1);
    CHECK(w.contains("requires EXT_made_up, which rayprobe ignores"));
    b.m.extensionsUsed = b.m.extensionsRequired = {"KHR_draco_mesh_compression"};
    const std::string path = b.write("draco.gltf", false);
    REQUIRE_THROWS_WITH(sc::read_gltf(path), Contains("requires KHR_draco_mesh_compression"));
  }
  SECTION("NaN and infinite positions: in the buffer, or made by a node's transform") {
    const float nan = std::nanf("");
    std::vector<vec3> bad = tri;
    bad[1].y = static_cast<double>(nan);
    tinygltf::Primitive p = b.primitive(bad, {}, {0, 1, 2});
    auto& acc = b.m.accessors[static_cast<std::size_t>(p.attributes["POSITION"])];
    acc.minValues.clear();  // JSON cannot hold the NaN bound
    acc.maxValues.clear();
    b.set_scene({b.add_node(mesh_node(b.add_mesh({p}, "nan")))});
    const std::string path = b.write("nan_position.gltf", false);
    REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::parse_error);
    REQUIRE_THROWS_WITH(
        sc::read_gltf(path),
        Contains(path) && Contains("POSITION: accessor 0 element 1 is not a finite number"));

    model_builder big;
    tinygltf::Node n =
        mesh_node(big.add_mesh({big.primitive({{1, 0, 0}, {2, 0, 0}, {0, 3, 0}}, {}, {})}));
    n.scale = {1e308, 1e308, 1e308};  // finite in the file, infinite once applied
    big.set_scene({big.add_node(n)});
    const std::string overflow = big.write("overflow_position.gltf", false);
    REQUIRE_THROWS_AS(sc::read_gltf(overflow), rayprobe::parse_error);
    REQUIRE_THROWS_WITH(
        sc::read_gltf(overflow),
        Contains(overflow) && Contains("node 0: a transformed position is not finite"));
  }
  SECTION("tinygltf's own warnings reach the handler, naming the file") {
    b.set_scene({b.add_node(mesh_node(b.add_mesh({b.primitive(tri, {}, {0, 1, 2})})))});
    const std::string plain = read_text(b.write("plain.gltf", false));
    const auto brace = plain.find('{');
    REQUIRE(brace != std::string::npos);
    // an image whose file is missing: tinygltf loads the scene and warns about it
    const std::string path = out_path("missing_image.gltf");
    write_text(path, plain.substr(0, brace + 1) +
                         "\"images\": [{\"uri\": \"gltf_no_such_texture.png\"}], " +
                         plain.substr(brace + 1));
    warnings w;
    CHECK(sc::read_gltf(path, w.handler()).objects.size() == 1);
    INFO("warnings: " << w.list.size());
    for (const auto& line : w.list) INFO(line);
    CHECK(w.contains("[rayprobe.gltf] " + path + ": "));
    CHECK(w.contains("image[0]"));
  }
  SECTION("a node hierarchy with a cycle") {
    const int mesh = b.add_mesh({b.primitive(tri, {}, {})});
    tinygltf::Node n0 = mesh_node(mesh), n1 = mesh_node(mesh);
    n0.children = {1};
    n1.children = {0};
    b.add_node(n0);
    b.add_node(n1);
    b.set_scene({0});
    const std::string path = b.write("cycle.gltf", false);
    REQUIRE_THROWS_AS(sc::read_gltf(path), rayprobe::parse_error);
    REQUIRE_THROWS_WITH(sc::read_gltf(path), Contains(path));
  }
}

TEST_CASE("gltf: SPD tetra:2 exported as glTF reads back with the same triangles", "[gltf]") {
  const sc::scene spd = sc::spd::generate("tetra", 2);
  REQUIRE(spd.objects.size() == 16);
  std::vector<vec3> pos;
  for (const sc::object& o : spd.objects) {
    const auto& v = std::get<sc::polygon>(o.geometry).vertices;
    REQUIRE(v.size() == 3);
    pos.insert(pos.end(), v.begin(), v.end());
  }
  model_builder b;
  b.set_scene({b.add_node(mesh_node(b.add_mesh({b.primitive(pos, {}, {})})))});
  for (const bool binary : {false, true}) {
    const sc::scene s =
        sc::read_gltf(b.write(binary ? "tetra2.glb" : "tetra2.gltf", binary), warnings().handler());
    REQUIRE(s.objects.size() == spd.objects.size());
    for (std::size_t i = 0; i < s.objects.size(); ++i) {
      const auto& a = std::get<sc::polygon>(s.objects[i].geometry).vertices;
      const auto& e = std::get<sc::polygon>(spd.objects[i].geometry).vertices;
      for (int k = 0; k < 3; ++k)
        CHECK(near(a[static_cast<std::size_t>(k)], e[static_cast<std::size_t>(k)], 1e-6));
    }
  }
}
