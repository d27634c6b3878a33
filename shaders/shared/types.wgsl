// GPU-shaped scene data. Twin of src/layout.rs: the same structs, the same
// member order and offsets (tests/suite/layout.rs checks them with naga).
// A 3-vector in a storage struct is a vec3<f32> only where a 4-byte member
// follows it at an offset of 12 mod 16, so that the offsets equal those of
// Rust's [f32; 3] (all of them do now). The structs read most are
// stored as vec4 words (TriangleWords, SphereWords, LightWords,
// BvhNodeWords, PhotonWords) and decoded in member order by triangle(), light(), ...:
// llvmpipe pays per load, one loop over the SIMD lanes for each vector or
// scalar (docs/performance.md), so four vec4 loads beat ten member loads.

struct Triangle {
    p0: vec3<f32>,
    material: u32,
    p1: vec3<f32>,
    light: u32,
    p2: vec3<f32>,
    flags: u32,
    n0: u32,
    n1: u32,
    n2: u32,
    // Index of its corner uvs (aux block at frame.uv_base), or NONE.
    uv: u32,
}

// A Triangle as stored: its 64 bytes as four vectors, in member order.
struct TriangleWords {
    a: vec4<u32>,
    b: vec4<u32>,
    c: vec4<u32>,
    d: vec4<u32>,
}

fn triangle(w: TriangleWords) -> Triangle {
    return Triangle(bitcast<vec3<f32>>(w.a.xyz), w.a.w, bitcast<vec3<f32>>(w.b.xyz), w.b.w, bitcast<vec3<f32>>(w.c.xyz), w.c.w, w.d.x, w.d.y, w.d.z, w.d.w);
}

struct Sphere {
    center: vec3<f32>,
    radius: f32,
    material: u32,
    light: u32,
    flags: u32,
    // A disk's normal (FLAG_DISK), octahedral.
    axis: u32,
}

// A Sphere as stored: its 32 bytes as two vectors, in member order.
struct SphereWords {
    a: vec4<u32>,
    b: vec4<u32>,
}

fn sphere(w: SphereWords) -> Sphere {
    return Sphere(bitcast<vec3<f32>>(w.a.xyz), bitcast<f32>(w.a.w), w.b.x, w.b.y, w.b.z, w.b.w);
}

struct Material {
    kind: u32,
    medium: u32,
    priority: i32,
    textures: u32,
    albedo: vec4<f32>,
    params: vec4<f32>,
    extra: vec4<f32>,
    tangent: vec4<f32>,
}

// A Material as a uniform holds it (HOT_SHADING): the kind and its padding
// as one vector, since a uniform's array<u32, 3> would need a 16-byte
// stride.
struct MaterialWords {
    head: vec4<u32>,
    albedo: vec4<f32>,
    params: vec4<f32>,
    extra: vec4<f32>,
    tangent: vec4<f32>,
}

fn material(w: MaterialWords) -> Material {
    return Material(w.head.x, w.head.y, bitcast<i32>(w.head.z), w.head.w, w.albedo, w.params, w.extra, w.tangent);
}

struct Light {
    emission: vec3<f32>,
    kind: u32,
    prim: u32,
    area: f32,
    select_pdf: f32,
    flags: u32,
    position: vec3<f32>,
    cos_outer: f32,
    direction: vec3<f32>,
    cos_inner: f32,
}

// A Light as stored: its 64 bytes as four vectors, in member order.
struct LightWords {
    a: vec4<u32>,
    b: vec4<u32>,
    c: vec4<u32>,
    d: vec4<u32>,
}

fn light(w: LightWords) -> Light {
    return Light(bitcast<vec3<f32>>(w.a.xyz), w.a.w, w.b.x, bitcast<f32>(w.b.y), bitcast<f32>(w.b.z), w.b.w, bitcast<vec3<f32>>(w.c.xyz), bitcast<f32>(w.c.w), bitcast<vec3<f32>>(w.d.xyz), bitcast<f32>(w.d.w));
}

struct BvhNode {
    min: vec3<f32>,
    count: u32,
    max: vec3<f32>,
    first: u32,
}

// A BvhNode as stored: its 32 bytes as two vectors, in member order.
struct BvhNodeWords {
    a: vec4<u32>,
    b: vec4<u32>,
}

fn bvh_node(w: BvhNodeWords) -> BvhNode {
    return BvhNode(bitcast<vec3<f32>>(w.a.xyz), w.a.w, bitcast<vec3<f32>>(w.b.xyz), w.b.w);
}

// A CWBVH node: obvhs's 80-byte CwBvhNode as 20 words (encoding documented
// in src/bvh/cwbvh.rs and decoded in bvh/cwbvh.wgsl).
struct CwNode {
    d: array<vec4<u32>, 5>,
}

struct Frame {
    cam_pos: vec4<f32>,
    cam_forward: vec4<f32>,
    cam_right: vec4<f32>,
    cam_up: vec4<f32>,
    sky: vec4<f32>,
    width: u32,
    height: u32,
    max_depth: u32,
    seed: u32,
    sample_start: u32,
    sample_count: u32,
    num_lights: u32,
    sky_light: u32,
    num_triangles: u32,
    num_spheres: u32,
    row_start: u32,
    row_count: u32,
    num_instances: u32,
    instance_base: u32,
    uv_base: u32,
    num_csgs: u32,
    csg_base: u32,
    tri_shift: u32,
    node_shift: u32,
    film_row: u32,
    num_media: u32,
    media_base: u32,
    camera_medium: u32,
    texture_base: u32,
    space_base: u32,
    num_portals: u32,
    portal_base: u32,
    qmc_dims: u32,
}

// Photon mapping (src/layout.rs: Photon, GridRange, PhotonParams).
struct Photon {
    pos: vec3<f32>,
    id: u32,
    power: vec3<f32>,
    dir: u32,
    normal: vec3<f32>,
    // Caustic photons with an adaptive radius: their neighbours within rc.
    neighbours: u32,
}

// A Photon as stored: its 48 bytes as three vectors (pos + id, power + dir,
// normal + pad), in the member order above.
struct PhotonWords {
    a: vec4<u32>,
    b: vec4<u32>,
    c: vec4<u32>,
}

fn photon(w: PhotonWords) -> Photon {
    return Photon(bitcast<vec3<f32>>(w.a.xyz), w.a.w, bitcast<vec3<f32>>(w.b.xyz), w.b.w, bitcast<vec3<f32>>(w.c.xyz), w.c.w);
}

// Its position alone (one vector read where photon() reads three): grid
// scans test the distance first and read the rest only within the radius.
fn photon_pos(w: vec4<u32>) -> vec3<f32> {
    return bitcast<vec3<f32>>(w.xyz);
}

// Its id alone (one vector read where photon() reads three).
fn photon_id(w: PhotonWords) -> u32 {
    return w.a.w;
}

fn words(p: Photon) -> PhotonWords {
    return PhotonWords(vec4<u32>(bitcast<vec3<u32>>(p.pos), p.id), vec4<u32>(bitcast<vec3<u32>>(p.power), p.dir), vec4<u32>(bitcast<vec3<u32>>(p.normal), p.neighbours));
}

struct GridRange {
    start_off: u32,
    item_off: u32,
    mask: u32,
    inv_cell: f32,
}

struct PhotonParams {
    scene_sphere: vec4<f32>,
    pass_index: u32,
    paths: u32,
    capacity: u32,
    q: f32,
    radius: f32,
    caustic_radius: f32,
    record_fraction: f32,
    final_gather: u32,
    num_caustic: u32,
    num_global: u32,
    build_grid: u32,
    build_n: u32,
    emit_base: u32,
    guided: u32,
    _pad1: u32,
    caustic_k: u32,
    grids: array<GridRange, 3>,
}
