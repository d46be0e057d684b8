#include "aam/model_file.hpp"

#include "core/atomic_output.hpp"
#include "core/error.hpp"

#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace facedrive::aam
{
namespace
{

static_assert(std::endian::native == std::endian::little, ".aam files are little-endian; add byte swapping");

constexpr char magic[8] = {'F', 'D', 'A', 'A', 'M', '\r', '\n', '\x1a'};
constexpr std::size_t header_bytes = 8 + 4 + 4 + 8;
constexpr std::size_t trailer_bytes = 8;

std::uint64_t fnv1a64(const char* data, std::size_t size)
{
    std::uint64_t hash = 1469598103934665603ull;
    for (std::size_t i = 0; i < size; ++i)
    {
        hash ^= static_cast<unsigned char>(data[i]);
        hash *= 1099511628211ull;
    }
    return hash;
}

class Writer
{
public:
    template <typename T>
    void put(T value)
    {
        const auto* p = reinterpret_cast<const char*>(&value);
        bytes_.append(p, sizeof(T));
    }
    template <typename T>
    void put_array(const T* data, std::size_t count)
    {
        bytes_.append(reinterpret_cast<const char*>(data), count * sizeof(T));
    }
    void put_string(const std::string& s)
    {
        put(static_cast<std::uint32_t>(s.size()));
        bytes_.append(s);
    }
    void put_count(Eigen::Index n) { put(static_cast<std::int32_t>(n)); }
    [[nodiscard]] std::string& bytes() { return bytes_; }

private:
    std::string bytes_;
};

class Reader
{
public:
    Reader(const char* data, std::size_t size, std::string name)
        : data_(data), size_(size), name_(std::move(name))
    {
    }

    template <typename T>
    T get(const char* what)
    {
        T value;
        need(sizeof(T), what);
        std::memcpy(&value, data_ + pos_, sizeof(T));
        pos_ += sizeof(T);
        return value;
    }
    template <typename T>
    void get_array(T* out, std::size_t count, const char* what)
    {
        need(count * sizeof(T), what);
        if (count == 0)
        {
            return; // `out` may be null then (an empty Eigen matrix), and memcpy must not see a null pointer
        }
        std::memcpy(out, data_ + pos_, count * sizeof(T));
        pos_ += count * sizeof(T);
    }
    std::string get_string(const char* what)
    {
        const auto n = get<std::uint32_t>(what);
        need(n, what);
        std::string s(data_ + pos_, n);
        pos_ += n;
        return s;
    }
    // A count in [lo, hi].
    int get_count(const char* what, long lo, long hi)
    {
        const auto n = get<std::int32_t>(what);
        if (n < lo || n > hi)
        {
            fail(std::string(what) + " is " + std::to_string(n) + ", expected " + std::to_string(lo) + ".." +
                 std::to_string(hi));
        }
        return n;
    }
    [[noreturn]] void fail(const std::string& message) const
    {
        throw Error(name_ + ": invalid .aam model at byte " + std::to_string(pos_ + header_bytes) + ": " +
                    message);
    }
    [[nodiscard]] bool at_end() const { return pos_ == size_; }

    // Checks, before anything is allocated, that the rest of the file holds `count` elements of
    // `element_bytes`: a damaged count cannot make the reader allocate more than the file's own length.
    void expect(std::size_t count, std::size_t element_bytes, const char* what) const
    {
        if (count > (size_ - pos_) / element_bytes)
        {
            fail(std::string("truncated: ") + what + " would need " + std::to_string(count) + " x " +
                 std::to_string(element_bytes) + " bytes, " + std::to_string(size_ - pos_) + " remain");
        }
    }

private:
    void need(std::size_t n, const char* what) const
    {
        if (n > size_ - pos_)
        {
            fail(std::string("truncated while reading ") + what);
        }
    }
    const char* data_;
    std::size_t size_;
    std::size_t pos_ = 0;
    std::string name_;
};

void write_level(Writer& w, const AamLevel& level)
{
    const ShapeModel& s = level.shape;
    w.put(level.frame_scale);
    w.put_count(s.vertex_count());
    w.put_count(s.mode_count());
    w.put(s.retained_variance);
    w.put_array(s.mean.data(), static_cast<std::size_t>(s.mean.size()));
    w.put_array(s.modes.data(), static_cast<std::size_t>(s.modes.size()));
    w.put_array(s.variances.data(), static_cast<std::size_t>(s.variances.size()));
    w.put_array(s.similarity_basis.data(), static_cast<std::size_t>(s.similarity_basis.size()));
    w.put_count(static_cast<Eigen::Index>(s.triangles.size()));
    for (const Triangle& t : s.triangles)
    {
        w.put_array(t.data(), 3);
    }
    const WarpTable& t = level.warp;
    w.put_count(t.width);
    w.put_count(t.height);
    w.put(t.origin.x());
    w.put(t.origin.y());
    w.put_count(t.pixel_count());
    w.put_array(t.pixel.data(), t.pixel.size());
    w.put_array(t.triangle.data(), t.triangle.size());
    w.put_array(t.weights.data()->data(), 3 * t.weights.size());
    const AppearanceModel& a = level.appearance;
    w.put_count(a.mode_count());
    w.put(a.retained_variance);
    w.put_array(a.mean.data(), static_cast<std::size_t>(a.mean.size()));
    w.put_array(a.modes.data(), static_cast<std::size_t>(a.modes.size()));
    w.put_array(a.variances.data(), static_cast<std::size_t>(a.variances.size()));
    w.put_count(level.update.rows());
    w.put_count(level.update.cols());
    w.put_array(level.update.data(), static_cast<std::size_t>(level.update.size()));
}

AamLevel read_level(Reader& r)
{
    AamLevel level;
    level.frame_scale = r.get<float>("level frame scale");
    if (!(level.frame_scale > 0 && level.frame_scale <= 1))
    {
        r.fail("level frame scale " + std::to_string(level.frame_scale) + " is not in (0, 1]");
    }
    ShapeModel& s = level.shape;
    const int n = r.get_count("vertex count", 3, 100000);
    const int k = r.get_count("shape mode count", 0, 2 * n);
    s.retained_variance = r.get<float>("shape retained variance");
    r.expect(2 * static_cast<std::size_t>(n) * (static_cast<std::size_t>(k) + 5), sizeof(float),
             "the shape model");
    s.mean.resize(2, n);
    r.get_array(s.mean.data(), 2 * static_cast<std::size_t>(n), "mean shape");
    s.modes.resize(2 * n, k);
    r.get_array(s.modes.data(), 2 * static_cast<std::size_t>(n) * k, "shape modes");
    s.variances.resize(k);
    r.get_array(s.variances.data(), static_cast<std::size_t>(k), "shape variances");
    s.similarity_basis.resize(2 * n, 4);
    r.get_array(s.similarity_basis.data(), 8 * static_cast<std::size_t>(n), "similarity basis");
    const int triangles = r.get_count("triangle count", 1, 65535);
    r.expect(static_cast<std::size_t>(triangles), sizeof(Triangle), "the triangles");
    s.triangles.resize(static_cast<std::size_t>(triangles));
    for (Triangle& t : s.triangles)
    {
        r.get_array(t.data(), 3, "triangles");
        for (int v : t)
        {
            if (v < 0 || v >= n)
            {
                r.fail("triangle vertex " + std::to_string(v) + " outside 0.." + std::to_string(n - 1));
            }
        }
    }
    WarpTable& t = level.warp;
    t.width = r.get_count("frame width", 1, 1 << 14);
    t.height = r.get_count("frame height", 1, 1 << 14);
    t.origin.x() = r.get<float>("frame origin");
    t.origin.y() = r.get<float>("frame origin");
    const int m = r.get_count("pixel count", 1, static_cast<long>(t.width) * t.height);
    r.expect(static_cast<std::size_t>(m), sizeof(std::int32_t) + sizeof(std::uint16_t) + 3 * sizeof(float),
             "the pixel table");
    t.pixel.resize(static_cast<std::size_t>(m));
    r.get_array(t.pixel.data(), t.pixel.size(), "pixel list");
    t.triangle.resize(static_cast<std::size_t>(m));
    r.get_array(t.triangle.data(), t.triangle.size(), "pixel triangles");
    t.weights.resize(static_cast<std::size_t>(m));
    r.get_array(t.weights.data()->data(), 3 * t.weights.size(), "pixel weights");
    for (int i = 0; i < m; ++i)
    {
        if (t.pixel[i] < 0 || t.pixel[i] >= t.width * t.height || t.triangle[i] >= triangles)
        {
            r.fail("pixel table entry " + std::to_string(i) + " out of range");
        }
    }
    t.triangles = s.triangles;
    AppearanceModel& a = level.appearance;
    const int modes = r.get_count("appearance mode count", 0, m);
    a.retained_variance = r.get<float>("appearance retained variance");
    r.expect(static_cast<std::size_t>(m) * (static_cast<std::size_t>(modes) + 1), sizeof(float),
             "the appearance model");
    a.mean.resize(m);
    r.get_array(a.mean.data(), static_cast<std::size_t>(m), "mean appearance");
    a.modes.resize(m, modes);
    r.get_array(a.modes.data(), static_cast<std::size_t>(m) * modes, "appearance modes");
    a.variances.resize(modes);
    r.get_array(a.variances.data(), static_cast<std::size_t>(modes), "appearance variances");
    const int rows = r.get_count("update matrix rows", 4 + k, 4 + k);
    const int cols = r.get_count("update matrix columns", m, m);
    r.expect(static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols), sizeof(float),
             "the update matrix");
    level.update.resize(rows, cols);
    r.get_array(level.update.data(), static_cast<std::size_t>(rows) * cols, "update matrix");
    return level;
}

void write_refinement(Writer& w, const std::optional<LandmarkRefinement>& refinement)
{
    w.put<std::int32_t>(refinement ? 1 : 0);
    if (!refinement)
    {
        return;
    }
    const LandmarkRegressor& r = refinement->regressor;
    if (refinement->points.size() != r.columns().size())
    {
        // The reader takes one mesh point per regressed column; anything else would write a file it refuses.
        throw Error("aam: the landmark refinement has " + std::to_string(refinement->points.size()) +
                    " mesh points for " + std::to_string(r.columns().size()) + " regressed landmarks");
    }
    w.put_count(refinement->landmark_count);
    w.put_count(static_cast<Eigen::Index>(r.columns().size()));
    w.put_array(r.columns().data(), r.columns().size());
    w.put_array(r.mean().data(), static_cast<std::size_t>(r.mean().size()));
    for (const candide::SurfacePoint& p : refinement->points)
    {
        w.put<std::int32_t>(p.count);
        w.put_array(p.vertices.data(), p.vertices.size());
        w.put_array(p.weights.data(), p.weights.size());
    }
    w.put_count(static_cast<Eigen::Index>(refinement->mesh.size()));
    for (const auto& t : refinement->mesh)
    {
        w.put_array(t.data(), 3);
    }
    w.put_count(static_cast<Eigen::Index>(r.stages().size()));
    for (const LandmarkRegressorStage& stage : r.stages())
    {
        w.put(stage.window_px);
        w.put_array(stage.R.data(), static_cast<std::size_t>(stage.R.size()));
        w.put_array(stage.b.data(), static_cast<std::size_t>(stage.b.size()));
    }
}

// The refinement section (format version 3): every index checked against the model's vertices.
std::optional<LandmarkRefinement> read_refinement(Reader& r, int vertex_count)
{
    const int present = r.get_count("refinement flag", 0, 1);
    if (present == 0)
    {
        return std::nullopt;
    }
    LandmarkRefinement out;
    out.landmark_count = r.get_count("refinement landmark count", 3, 4096);
    const int used = r.get_count("refinement column count", 3, out.landmark_count);
    r.expect(static_cast<std::size_t>(used), 3 * sizeof(std::int32_t), "the refinement's columns");
    std::vector<int> columns(static_cast<std::size_t>(used));
    r.get_array(columns.data(), columns.size(), "refinement columns");
    for (std::size_t i = 0; i < columns.size(); ++i)
    {
        if (columns[i] < 0 || columns[i] >= out.landmark_count || (i > 0 && columns[i] <= columns[i - 1]))
        {
            r.fail("refinement column " + std::to_string(i) + " is not an increasing landmark index below " +
                   std::to_string(out.landmark_count));
        }
    }
    Eigen::Matrix2Xf mean(2, used);
    r.get_array(mean.data(), 2 * static_cast<std::size_t>(used), "refinement mean shape");
    for (int i = 0; i < used; ++i)
    {
        candide::SurfacePoint p;
        p.count = r.get_count("refinement landmark vertex count", 1, candide::SurfacePoint::max_vertices);
        r.get_array(p.vertices.data(), p.vertices.size(), "refinement landmark vertices");
        r.get_array(p.weights.data(), p.weights.size(), "refinement landmark weights");
        for (int k = 0; k < p.count; ++k)
        {
            if (p.vertices[static_cast<std::size_t>(k)] < 0 ||
                p.vertices[static_cast<std::size_t>(k)] >= vertex_count)
            {
                r.fail("refinement landmark " + std::to_string(i) + " names a vertex outside 0.." +
                       std::to_string(vertex_count - 1));
            }
        }
        out.points.push_back(p);
    }
    const int triangles = r.get_count("refinement triangle count", 1, 65535);
    r.expect(static_cast<std::size_t>(triangles), 3 * sizeof(std::int32_t), "the refinement's triangles");
    out.mesh.resize(static_cast<std::size_t>(triangles));
    for (auto& t : out.mesh)
    {
        r.get_array(t.data(), 3, "refinement triangles");
        for (int v : t)
        {
            if (v < 0 || v >= vertex_count)
            {
                r.fail("refinement triangle vertex " + std::to_string(v) + " outside 0.." +
                       std::to_string(vertex_count - 1));
            }
        }
    }
    const int stage_count = r.get_count("refinement stage count", 1, 64);
    std::vector<LandmarkRegressorStage> stages(static_cast<std::size_t>(stage_count));
    const LandmarkRegressor shape_only(columns, mean, {});
    const Eigen::Index d = shape_only.descriptor_length();
    for (LandmarkRegressorStage& stage : stages)
    {
        stage.window_px = r.get<float>("refinement window");
        if (!(stage.window_px > 0 && stage.window_px < 1e5f))
        {
            r.fail("refinement window " + std::to_string(stage.window_px) + " is not a positive size");
        }
        r.expect(static_cast<std::size_t>(2 * used) * static_cast<std::size_t>(d + 1), sizeof(float),
                 "a refinement stage");
        stage.R.resize(2 * used, d);
        r.get_array(stage.R.data(), static_cast<std::size_t>(stage.R.size()), "refinement regression matrix");
        stage.b.resize(2 * used);
        r.get_array(stage.b.data(), static_cast<std::size_t>(stage.b.size()), "refinement offsets");
    }
    out.regressor = LandmarkRegressor(std::move(columns), std::move(mean), std::move(stages));
    return out;
}

} // namespace

std::string serialise_model(const AamModel& model)
{
    Writer w;
    const TrainingSettings& s = model.settings;
    w.put_string(s.source);
    w.put_string(s.scheme);
    w.put<std::int32_t>(s.sample_count);
    w.put(s.shape_variance);
    w.put(s.appearance_variance);
    w.put<std::int32_t>(s.max_shape_modes);
    w.put<std::int32_t>(s.max_appearance_modes);
    w.put(s.model_width_px);
    w.put<std::int32_t>(s.level_count);
    const BoxToShape& b = model.box_to_shape;
    w.put(b.scale_per_box_px);
    w.put(b.angle_rad);
    w.put(b.offset_x);
    w.put(b.offset_y);
    w.put<std::int32_t>(b.samples);
    w.put<std::int32_t>(model.source_vertex_count);
    w.put_count(static_cast<Eigen::Index>(model.added_vertices.size()));
    for (const candide::EdgeVertex& v : model.added_vertices)
    {
        w.put<std::int32_t>(v.a);
        w.put<std::int32_t>(v.b);
        w.put(v.t);
    }
    w.put_count(static_cast<Eigen::Index>(model.levels.size()));
    for (const AamLevel& level : model.levels)
    {
        write_level(w, level);
    }
    write_refinement(w, model.refinement);
    const std::string& payload = w.bytes();
    std::string out(magic, sizeof magic);
    auto append = [&out](auto value) { out.append(reinterpret_cast<const char*>(&value), sizeof value); };
    append(aam_format_version);
    append(std::uint32_t{0});
    append(static_cast<std::uint64_t>(payload.size()));
    out += payload;
    append(fnv1a64(payload.data(), payload.size()));
    return out;
}

AamModel deserialise_model(const std::string& bytes, const std::string& name)
{
    if (bytes.size() < sizeof magic || std::memcmp(bytes.data(), magic, sizeof magic) != 0)
    {
        throw Error(name + ": not a facedrive .aam model (bad magic bytes)");
    }
    if (bytes.size() < header_bytes + trailer_bytes)
    {
        throw Error(name + ": truncated .aam model (" + std::to_string(bytes.size()) +
                    " bytes, header incomplete)");
    }
    std::uint32_t version = 0;
    std::uint64_t payload_size = 0;
    std::memcpy(&version, bytes.data() + 8, 4);
    std::memcpy(&payload_size, bytes.data() + 16, 8);
    if (version < aam_oldest_readable_version || version > aam_format_version)
    {
        throw Error(name + ": .aam format version " + std::to_string(version) +
                    ", this build reads versions " + std::to_string(aam_oldest_readable_version) + ".." +
                    std::to_string(aam_format_version) + " (retrain the model)");
    }
    if (payload_size != bytes.size() - header_bytes - trailer_bytes)
    {
        throw Error(name + ": truncated or padded .aam model (header says " + std::to_string(payload_size) +
                    " payload bytes, file has " +
                    std::to_string(bytes.size() - header_bytes - trailer_bytes) + ")");
    }
    const char* payload = bytes.data() + header_bytes;
    std::uint64_t stored = 0;
    std::memcpy(&stored, payload + payload_size, 8);
    if (stored != fnv1a64(payload, payload_size))
    {
        throw Error(name + ": corrupted .aam model (checksum mismatch)");
    }
    Reader r(payload, payload_size, name);
    AamModel model;
    TrainingSettings& s = model.settings;
    s.source = r.get_string("training source");
    s.scheme = r.get_string("landmark scheme");
    s.sample_count = r.get<std::int32_t>("sample count");
    s.shape_variance = r.get<float>("shape variance");
    s.appearance_variance = r.get<float>("appearance variance");
    s.max_shape_modes = r.get<std::int32_t>("max shape modes");
    s.max_appearance_modes = r.get<std::int32_t>("max appearance modes");
    s.model_width_px = r.get<float>("model width");
    s.level_count = r.get<std::int32_t>("level count");
    BoxToShape& b = model.box_to_shape;
    b.scale_per_box_px = r.get<float>("box scale");
    b.angle_rad = r.get<float>("box angle");
    b.offset_x = r.get<float>("box offset");
    b.offset_y = r.get<float>("box offset");
    b.samples = r.get<std::int32_t>("box samples");
    model.source_vertex_count = r.get<std::int32_t>("source vertex count");
    const int added = r.get_count("added vertex count", 0, 65535);
    for (int i = 0; i < added; ++i)
    {
        candide::EdgeVertex v;
        v.a = r.get<std::int32_t>("added vertex");
        v.b = r.get<std::int32_t>("added vertex");
        v.t = r.get<float>("added vertex fraction");
        if (v.a < 0 || v.a >= model.source_vertex_count || v.b < 0 || v.b >= model.source_vertex_count ||
            v.a == v.b || !(v.t > 0.0f && v.t < 1.0f))
        {
            r.fail("added vertex " + std::to_string(i) + " is not a point inside an edge of the " +
                   std::to_string(model.source_vertex_count) + " source vertices");
        }
        model.added_vertices.push_back(v);
    }
    const int levels = r.get_count("pyramid level count", 1, 8);
    for (int l = 0; l < levels; ++l)
    {
        model.levels.push_back(read_level(r));
        if (model.levels.back().shape.vertex_count() != model.levels.front().shape.vertex_count())
        {
            r.fail("pyramid levels disagree on the vertex count");
        }
    }
    if (model.vertex_count() != model.source_vertex_count + added)
    {
        r.fail("the levels have " + std::to_string(model.vertex_count()) + " vertices, expected " +
               std::to_string(model.source_vertex_count) + " source + " + std::to_string(added) + " added");
    }
    if (version >= 3)
    {
        model.refinement = read_refinement(r, model.vertex_count());
    }
    if (!r.at_end())
    {
        r.fail(version >= 3 ? "unexpected bytes after the refinement section"
                            : "unexpected bytes after the last level");
    }
    return model;
}

void save_model(const AamModel& model, const std::filesystem::path& file)
{
    const std::string bytes = serialise_model(model);
    write_file_atomically(file, [&](std::ostream& out)
                          { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

AamModel load_model(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in)
    {
        throw Error("cannot open AAM model " + file.string());
    }
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return deserialise_model(bytes, file.string());
}

} // namespace facedrive::aam
