// The scene's bind group (group 0), in the order of src/gpu/upload.rs.
// Every scene array is read through an accessor (triangle_at, sphere_at,
// material_at, light_at, bvh_node_at, cw_node_at, prim_ref_at), which hides
// how it is stored:
// - triangles, spheres, lights and BVH2 nodes as vec4 words (the *Words
//   structs of shared/types.wgsl): llvmpipe loads each vector in one loop
//   over the SIMD lanes, each scalar member in one of its own;
// - with SPLIT_GEOMETRY (a scene above the device's storage-binding limit)
//   the triangles and nodes cut into 6 chunks of 2^shift elements
//   (frame.tri_shift, frame.node_shift), chunk 0 at its usual binding, the
//   others at bindings 32.. (triangles) and 40.. (nodes);
// - with HOT_GEOMETRY / HOT_SHADING a small scene's arrays from uniforms;
// - with LEAF_WORDS the BVH's references beside their primitives' data.
#import shared/types.wgsl

@group(0) @binding(0) var<uniform> frame: Frame;
#ifdef HOT_GEOMETRY
// A small scene's whole CWBVH, triangles and primitive references, as a
// uniform (HOT_GEOMETRY, added by src/gpu/upload.rs when they fit): the
// accessors below read them from it. llvmpipe gathers from a uniform
// instead of looping over the lanes as for a storage buffer. Its
// references are leaf words (LEAF_WORDS, leaf_word below).
struct Hot {
    nodes: array<CwNode, HOT_NODES>,
    tris: array<TriangleWords, HOT_TRIS>,
    leaf: array<vec4<u32>, 3 * HOT_REFS>,
}
@group(0) @binding(30) var<uniform> hot: Hot;
#endif
#ifdef SPLIT_GEOMETRY
@group(0) @binding(1) var<storage, read> triangles_0: array<TriangleWords>;
@group(0) @binding(32) var<storage, read> triangles_1: array<TriangleWords>;
@group(0) @binding(33) var<storage, read> triangles_2: array<TriangleWords>;
@group(0) @binding(34) var<storage, read> triangles_3: array<TriangleWords>;
@group(0) @binding(35) var<storage, read> triangles_4: array<TriangleWords>;
@group(0) @binding(36) var<storage, read> triangles_5: array<TriangleWords>;
fn triangle_at(i: u32) -> Triangle {
    let j = i & ((1u << frame.tri_shift) - 1u);
    switch (i >> frame.tri_shift) {
        case 0u: { return triangle(triangles_0[j]); }
        case 1u: { return triangle(triangles_1[j]); }
        case 2u: { return triangle(triangles_2[j]); }
        case 3u: { return triangle(triangles_3[j]); }
        case 4u: { return triangle(triangles_4[j]); }
        default: { return triangle(triangles_5[j]); }
    }
}
#else
@group(0) @binding(1) var<storage, read> triangles: array<TriangleWords>;
fn triangle_at(i: u32) -> Triangle {
#ifdef HOT_GEOMETRY
    return triangle(hot.tris[i]);
#else
    return triangle(triangles[i]);
#endif
}
#endif
@group(0) @binding(2) var<storage, read> spheres: array<SphereWords>;
fn sphere_at(i: u32) -> Sphere {
    return sphere(spheres[i]);
}
@group(0) @binding(3) var<storage, read> materials: array<Material>;
@group(0) @binding(4) var<storage, read> lights: array<LightWords>;
#ifdef HOT_SHADING
// A scene's materials and lights as a uniform too, when they fit
// (HOT_SHADING, added by src/gpu/upload.rs as HOT_GEOMETRY is).
struct HotShading {
    materials: array<MaterialWords, HOT_MATERIALS>,
    lights: array<LightWords, HOT_LIGHTS>,
    // The light CDF (aux_at(0 .. num_lights)), four to a vector.
    cdf: array<vec4<f32>, HOT_LIGHTS / 4>,
}
@group(0) @binding(31) var<uniform> hot_shading: HotShading;
#endif
fn material_at(i: u32) -> Material {
#ifdef HOT_SHADING
    return material(hot_shading.materials[i]);
#else
    return materials[i];
#endif
}
fn light_at(i: u32) -> Light {
#ifdef HOT_SHADING
    return light(hot_shading.lights[i]);
#else
    return light(lights[i]);
#endif
}
// The auxiliary block (src/scene_data.rs: aux_words): the light CDF, the
// environment map, the instances' records, the triangles' texture
// coordinates and the CSG records, as f32 words, read through aux_at.
@group(0) @binding(5) var<storage, read> aux_words: array<f32>;
fn aux_at(i: u32) -> f32 {
    return aux_words[i];
}
#ifdef HAS_CSG
// The same words four at a time, for the CSG records (seven vec4s each
// from frame.csg_base, a multiple of 4): llvmpipe pays per load, not per
// byte.
@group(0) @binding(45) var<storage, read> aux_quads: array<vec4<u32>>;
#endif
// Entry i < frame.num_lights of the light CDF.
fn light_cdf_at(i: u32) -> f32 {
#ifdef HOT_SHADING
    return hot_shading.cdf[i / 4u][i % 4u];
#else
    return aux_at(i);
#endif
}
#ifdef BVH_CWBVH
#ifdef SPLIT_GEOMETRY
@group(0) @binding(6) var<storage, read> cw_nodes_0: array<CwNode>;
@group(0) @binding(40) var<storage, read> cw_nodes_1: array<CwNode>;
@group(0) @binding(41) var<storage, read> cw_nodes_2: array<CwNode>;
@group(0) @binding(42) var<storage, read> cw_nodes_3: array<CwNode>;
@group(0) @binding(43) var<storage, read> cw_nodes_4: array<CwNode>;
@group(0) @binding(44) var<storage, read> cw_nodes_5: array<CwNode>;
fn cw_node_at(i: u32) -> CwNode {
    let j = i & ((1u << frame.node_shift) - 1u);
    switch (i >> frame.node_shift) {
        case 0u: { return cw_nodes_0[j]; }
        case 1u: { return cw_nodes_1[j]; }
        case 2u: { return cw_nodes_2[j]; }
        case 3u: { return cw_nodes_3[j]; }
        case 4u: { return cw_nodes_4[j]; }
        default: { return cw_nodes_5[j]; }
    }
}
#else
@group(0) @binding(6) var<storage, read> cw_nodes: array<CwNode>;
fn cw_node_at(i: u32) -> CwNode {
#ifdef HOT_GEOMETRY
    return hot.nodes[i];
#else
    return cw_nodes[i];
#endif
}
#endif
#else
#ifdef SPLIT_GEOMETRY
@group(0) @binding(6) var<storage, read> bvh_nodes_0: array<BvhNodeWords>;
@group(0) @binding(40) var<storage, read> bvh_nodes_1: array<BvhNodeWords>;
@group(0) @binding(41) var<storage, read> bvh_nodes_2: array<BvhNodeWords>;
@group(0) @binding(42) var<storage, read> bvh_nodes_3: array<BvhNodeWords>;
@group(0) @binding(43) var<storage, read> bvh_nodes_4: array<BvhNodeWords>;
@group(0) @binding(44) var<storage, read> bvh_nodes_5: array<BvhNodeWords>;
fn bvh_node_at(i: u32) -> BvhNode {
    let j = i & ((1u << frame.node_shift) - 1u);
    switch (i >> frame.node_shift) {
        case 0u: { return bvh_node(bvh_nodes_0[j]); }
        case 1u: { return bvh_node(bvh_nodes_1[j]); }
        case 2u: { return bvh_node(bvh_nodes_2[j]); }
        case 3u: { return bvh_node(bvh_nodes_3[j]); }
        case 4u: { return bvh_node(bvh_nodes_4[j]); }
        default: { return bvh_node(bvh_nodes_5[j]); }
    }
}
#else
@group(0) @binding(6) var<storage, read> bvh_nodes: array<BvhNodeWords>;
fn bvh_node_at(i: u32) -> BvhNode {
    return bvh_node(bvh_nodes[i]);
}
#endif
#endif
#ifdef LEAF_WORDS
// The primitive references as leaf words (LEAF_WORDS: a scene that is not
// split; src/gpu/upload.rs: leaf_words): in the BVH's order, three
// vectors per reference, the primitive's id in the first's w, then a
// triangle's corners in the three xyz or a sphere's SphereWords in the
// second and third. A leaf's primitives lie side by side and are read
// without a dependent load through the reference (traverse.wgsl:
// intersect_slot). From the hot uniform with HOT_GEOMETRY.
@group(0) @binding(7) var<storage, read> leaf_words: array<vec4<u32>>;
fn leaf_word(k: u32) -> vec4<u32> {
#ifdef HOT_GEOMETRY
    return hot.leaf[k];
#else
    return leaf_words[k];
#endif
}
fn prim_ref_at(i: u32) -> u32 {
    return leaf_word(3u * i).w;
}
#else
@group(0) @binding(7) var<storage, read> prim_refs: array<u32>;
fn prim_ref_at(i: u32) -> u32 {
#ifdef HOT_GEOMETRY
    return hot.leaf[3u * i].w;
#else
    return prim_refs[i];
#endif
}
#endif
