// The scene's bind group (group 0), in the order of src/gpu/upload.rs.
#import shared/types.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> triangles: array<Triangle>;
@group(0) @binding(2) var<storage, read> spheres: array<Sphere>;
@group(0) @binding(3) var<storage, read> materials: array<Material>;
@group(0) @binding(4) var<storage, read> lights: array<Light>;
@group(0) @binding(5) var<storage, read> light_cdf: array<f32>;
#ifdef BVH_CWBVH
@group(0) @binding(6) var<storage, read> cw_nodes: array<CwNode>;
#else
@group(0) @binding(6) var<storage, read> bvh_nodes: array<BvhNode>;
#endif
@group(0) @binding(7) var<storage, read> prim_refs: array<u32>;
