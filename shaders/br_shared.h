/* br_shared.h: the one definition of every layout and constant that both C++ and GLSL see.
 * Written in the common subset of C++ and GLSL 4.50: structs of 16-byte members only, so
 * that std140 / std430 and the C++ layout agree without padding rules (checked by
 * static_assert on the host and by a GPU round-trip test). */
#ifndef BR_SHARED_H
#define BR_SHARED_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace brickray::shared {
#define BR_UINT uint32_t
#define BR_VEC4 glm::vec4
#define BR_IVEC4 glm::ivec4
#define BR_UVEC4 glm::uvec4
#define BR_UVEC3 glm::uvec3
#define BR_FUNC inline
#define BR_CONST(type, name, value) constexpr type name = value
#define BR_REAL double
#define BR_RVEC3 glm::dvec3
#else
#define BR_UVEC3 uvec3
#define BR_FUNC
#define BR_UINT uint
#define BR_VEC4 vec4
#define BR_IVEC4 ivec4
#define BR_UVEC4 uvec4
#define BR_CONST(type, name, value) const type name = value
#define BR_REAL float
#define BR_RVEC3 vec3
#endif
/* BR_REAL: a real constant written once as a plain literal, double on the host and float in
 * GLSL. Each side then holds exactly the value its own literal had: the CPU oracle computes in
 * double and the host builds BrRenderParams in double, so a float constant there would move
 * their bits (0.15f promoted to double is not 0.15); GLSL gets the float of the same literal.
 * A constant that C++ and GLSL both use in float arithmetic is declared float instead. */

/* Page-table entry (R32UI): kind in the top 2 bits, payload below. */
BR_CONST(BR_UINT, BR_PAGE_KIND_SHIFT, 30u);
BR_CONST(BR_UINT, BR_PAGE_PAYLOAD_MASK, 0x3FFFFFFFu);
/* Nothing to draw: a missing brick with nothing resident at any coarser level (skipped, and the
 * frame is not final). An Empty brick of the file is not this: it holds the background value
 * and gets a constant entry, because a transfer function may make the background visible. */
BR_CONST(BR_UINT, BR_PAGE_EMPTY, 0u);
BR_CONST(BR_UINT, BR_PAGE_CONSTANT, 1u); /* payload: index into the constant-value texture */
BR_CONST(BR_UINT, BR_PAGE_RESIDENT, 2u); /* payload: slot coordinates, 10 bits per axis */
BR_CONST(BR_UINT, BR_PAGE_MISSING, 3u);  /* not resident: payload is the brick's id (below) */
/* A missing brick's payload: its global id (bricks of level 0 first, then level 1, ...) and a
 * flag that the residency manager sets when the brick cannot be loaded (bad on disk). */
BR_CONST(BR_UINT, BR_MISSING_ID_MASK, 0x1FFFFFFFu);
BR_CONST(BR_UINT, BR_MISSING_BAD, 0x20000000u);
/* Levels of detail a page table can describe (level k has voxels 2^k times larger). */
BR_CONST(int, BR_MAX_LEVELS, 16);
BR_CONST(BR_UINT, BR_SLOT_COORD_BITS, 10u);
BR_CONST(BR_UINT, BR_SLOT_COORD_MASK, 0x3FFu);
/* Page-table entries, encoded and decoded once for C++ and GLSL. */
BR_FUNC BR_UINT br_entryKind(BR_UINT entry) {
    return entry >> BR_PAGE_KIND_SHIFT;
}
BR_FUNC BR_UINT br_entryPayload(BR_UINT entry) {
    return entry & BR_PAGE_PAYLOAD_MASK;
}
BR_FUNC BR_UINT br_encodeEntry(BR_UINT kind, BR_UINT payload) {
    return (kind << BR_PAGE_KIND_SHIFT) | payload;
}
/* A resident entry's slot coordinates, 10 bits per axis (slots per axis <= 1024). */
BR_FUNC BR_UINT br_encodeSlot(BR_UVEC3 slot) {
    return br_encodeEntry(BR_PAGE_RESIDENT, slot.x | (slot.y << BR_SLOT_COORD_BITS) |
                                                (slot.z << (2u * BR_SLOT_COORD_BITS)));
}
BR_FUNC BR_UVEC3 br_entrySlot(BR_UINT entry) {
    return BR_UVEC3(entry & BR_SLOT_COORD_MASK, (entry >> BR_SLOT_COORD_BITS) & BR_SLOT_COORD_MASK,
                    (entry >> (2u * BR_SLOT_COORD_BITS)) & BR_SLOT_COORD_MASK);
}
/* A missing entry's brick id and its bad flag (the payload of br_entryPayload). */
BR_FUNC BR_UINT br_missingId(BR_UINT payload) {
    return payload & BR_MISSING_ID_MASK;
}
BR_FUNC bool br_missingIsBad(BR_UINT payload) {
    return (payload & BR_MISSING_BAD) != 0u;
}

/* The sparse page table (PageDirectory, PageTable): each level's brick grid is cut into blocks
 * of BR_PAGE_BLOCK^3 entries, each level's first z a multiple of it. The directory (R32UI, one
 * entry per block, levels stacked along z) holds either the block's one entry, when all of its
 * entries are the same Empty or Constant entry (those kinds leave bit 31 clear), or BR_DIR_BLOCK
 * with the block's coordinates in the block atlas (R32UI, BR_PAGE_BLOCK^3 texels per block),
 * 10 bits per axis as a slot's. 8 rather than 16: a stored block is 2 KiB, not 16 KiB, which
 * every level with a Data brick pays at least once, and a surface stores fewer entries around it;
 * the directory (box / 512 entries) stays small (docs/BENCHMARKS.md "A sparse page directory"). */
BR_CONST(int, BR_PAGE_BLOCK, 8);
BR_CONST(BR_UINT, BR_DIR_BLOCK, 0x80000000u);
BR_FUNC bool br_dirIsBlock(BR_UINT dirEntry) {
    return (dirEntry & BR_DIR_BLOCK) != 0u;
}
BR_FUNC BR_UINT br_encodeDirBlock(BR_UVEC3 block) {
    return BR_DIR_BLOCK | block.x | (block.y << BR_SLOT_COORD_BITS) |
           (block.z << (2u * BR_SLOT_COORD_BITS));
}
BR_FUNC BR_UVEC3 br_dirBlock(BR_UINT dirEntry) {
    return br_entrySlot(dirEntry);
}

/* Width of the 2D layout of the constant-value texture. */
BR_CONST(int, BR_CONSTANTS_WIDTH, 1024);

/* Statistics counters (uint each, summed on the host in 64 bits). Each counter is spread over
 * BR_STAT_LANES lanes to keep every lane far below 2^32 on large frames. */
BR_CONST(int, BR_STAT_SAMPLES, 0);
BR_CONST(int, BR_STAT_BRICKS_ENTERED, 1);
BR_CONST(int, BR_STAT_RAYS_HIT, 2);
BR_CONST(int, BR_STAT_SAMPLES_EMPTY, 3); /* samples taken in regions the occupancy calls empty */
BR_CONST(int, BR_STAT_MAP_READS, 4);     /* distance-map (or occupancy) reads */
BR_CONST(int, BR_STAT_LEAPS, 5);         /* skips taken */
BR_CONST(int, BR_STAT_COARSER, 6);       /* bricks entered that were drawn from a coarser level */
/* BR_PROFILE variants: shader clock ticks (ARB_shader_clock), in units of 2^BR_PROFILE_SHIFT,
 * spent per phase: the ray's set-up, the skip test (map reads and leaps), the sample (page
 * table and texture fetches), classification and compositing (shading included), and the
 * ray's end (iso refinement and shading, image stores). */
BR_CONST(int, BR_STAT_PHASE_SETUP, 7);
BR_CONST(int, BR_STAT_PHASE_SKIP, 8);
BR_CONST(int, BR_STAT_PHASE_SAMPLE, 9);
BR_CONST(int, BR_STAT_PHASE_CLASSIFY, 10);
BR_CONST(int, BR_STAT_PHASE_END, 11);
BR_CONST(int, BR_STAT_PHASES, 5);
BR_CONST(int, BR_PROFILE_SHIFT, 6);
BR_CONST(int, BR_STAT_COUNT, 12);
BR_CONST(int, BR_STAT_LANES, 64);

/* Variant selectors. Interpolation, skipping method and mode are compile-time choices of the
 * ray caster (#define BR_INTERP, BR_METHOD, BR_MODE): llvmpipe executes both sides of a branch
 * under a mask even when its condition is uniform, so a runtime switch would make every sample
 * pay for every mode. Plain macros, so that GLSL's #if can compare them. */
#define BR_INTERP_LINEAR 0       /* hardware trilinear filtering */
#define BR_INTERP_NEAREST 1      /* texelFetch of the voxel containing the sample */
#define BR_INTERP_LINEAR_EXACT 2 /* trilinear from 8 texelFetches, float weights */

/* Skipping methods (SkipMethod in raycast/include/brickray/raycast/skip_maps.h). */
#define BR_METHOD_NONE 0
#define BR_METHOD_BRICKS 1
#define BR_METHOD_OCCUPANCY 2
#define BR_METHOD_CHEBYSHEV 3
#define BR_METHOD_CHEBYSHEV_ANISO 4
#define BR_METHOD_VOXEL_CLASSIFIED 5

/* Render modes. */
#define BR_MODE_DVR 0
#define BR_MODE_ISO 1
#define BR_MODE_MIP 2

/* BR_LOD (0 or 1): the bricked ray caster reads a page table per level of detail, picks each
 * sample's level from its pixel footprint, draws missing bricks from the finest resident
 * coarser level, and reports what it missed and what it used (residency feedback). */

/* Flags in BrRenderParams::skip.w. */
BR_CONST(int, BR_FLAG_COUNT_EMPTY, 1); /* count samples in empty regions (costs a fetch each) */
BR_CONST(int, BR_FLAG_SHADE, 2);       /* DVR: Blinn-Phong on every visible sample (br_lit) */
/* Levels of detail: the distance maps of levels 1.. are stacked too (levelRegions,
 * regionDims.w; br_skip.glsl), so a sample also reads the map of the level it wants, with no
 * margin. */
BR_CONST(int, BR_FLAG_LEVEL_MAPS, 4);
/* A part of a distributed frame (BR_PART) continues every ray from the frame in front of it
 * (BR_IMAGE_RESUME, BR_IMAGE_RESUME_DEPTH): DVR's exact compositing across processes. */
BR_CONST(int, BR_FLAG_RESUME, 8);

/* 2D transfer-function table (value x gradient magnitude), entry (i, j) at j * VALUES + i
 * (TransferFunction2D in raycast/include/brickray/raycast/transfer_function_2d.h). */
BR_CONST(int, BR_TF2D_VALUES, 256);
BR_CONST(int, BR_TF2D_GRADIENTS, 128);

/* Isosurface refinement: bisection steps between the two lattice samples around a crossing. */
BR_CONST(int, BR_ISO_BISECTIONS, 12);

/* Shading of the isosurface and of shaded DVR (RenderSettings::shade), Blinn-Phong with the
 * normal from the gradient, turned towards the viewer: albedo * (AMBIENT + DIFFUSE * n.l) +
 * SPECULAR * (n.h)^EXPONENT (br_lit() in raycast.comp and the reference renderer's lit(); the
 * host passes the exponent in BrRenderParams::light.w). */
BR_CONST(BR_REAL, BR_SHADE_AMBIENT, 0.15);
BR_CONST(BR_REAL, BR_SHADE_DIFFUSE, 0.75);
BR_CONST(BR_REAL, BR_SHADE_SPECULAR, 0.25);
BR_CONST(BR_REAL, BR_SHADE_EXPONENT, 32.0);
/* The headlight, a little above and to the right of the eye: the unit vector towards it from
 * the camera basis (world). The host computes it once per frame (BrRenderParams::light.xyz). */
BR_CONST(BR_REAL, BR_HEADLIGHT_UP, 0.35);
BR_CONST(BR_REAL, BR_HEADLIGHT_RIGHT, 0.25);
BR_FUNC BR_RVEC3 br_headlight(BR_RVEC3 forward, BR_RVEC3 up, BR_RVEC3 right) {
    return normalize(-forward + BR_HEADLIGHT_UP * up + BR_HEADLIGHT_RIGHT * right);
}
/* Jitter (RenderSettings::jitter): each ray's lattice starts a fraction j in [0, 1) of a step
 * later, from a hash of its pixel and the frame, so that the rings a regular lattice draws
 * become noise that does not depend on the run. An integer hash (the PCG output permutation,
 * Jarzynski and Olano 2020, "Hash functions for GPU rendering"), the same 32-bit arithmetic in
 * C++ and GLSL, and j = (h >> 8) / 2^24, exact in float and in double: the GPU and the CPU
 * reference start each ray at the same point. */
BR_FUNC BR_UINT br_pcgHash(BR_UINT v) {
    BR_UINT state = v * 747796405u + 2891336453u;
    BR_UINT word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}
BR_FUNC BR_REAL br_jitter(BR_UINT x, BR_UINT y, BR_UINT frame) {
    BR_UINT h = br_pcgHash(x + br_pcgHash(y + br_pcgHash(frame)));
    return BR_REAL(h >> 8u) * BR_REAL(1.0 / 16777216.0);
}
/* Pre-integrated classification (RenderSettings::preintegrated; preintegrate.comp builds the
 * table, raycast.comp reads it, raycast/src/preintegration.cpp is the double oracle). Entry k of
 * the 1D table (opacity a_k per voxel, straight colour c_k) has the extinction per step
 * sigma_k = step * -ln(1 - a_k), capped at BR_PREINT_MAX_EXTINCTION per voxel where a_k = 1 (then
 * 1 - exp(-sigma) is 1 in float for any step above 1/50 voxel, as the classic correction is).
 * sigma and sigma * c are linear between entries; a segment whose value runs linearly from
 * coordinate i to j (table entries) over one step has the opacity 1 - exp(-mean sigma) and the
 * extinction-weighted mean colour (Lum, Wilson and Ma 2004), both from differences of prefix
 * sums. Entry (front i, back j) of the N x N table (N = the 1D table's size) lies at j * N + i,
 * colour associated (premultiplied). Below BR_PREINT_SERIES, -ln(1 - a) and 1 - exp(-x) are
 * taken from their series, which keep the relative precision that float loses near 0. */
BR_CONST(BR_REAL, BR_PREINT_MAX_EXTINCTION, 1024.0);
BR_CONST(BR_REAL, BR_PREINT_SERIES, 0.0625);
/* Offset h of the tetrahedron gradient, in voxels (of the level the sample wants): half a voxel
 * keeps every gradient sample inside a region's one-voxel border (BrRenderParams::modeParams.z). */
BR_CONST(BR_REAL, BR_GRADIENT_OFFSET, 0.5);

/* Region occupancy (skip_occupancy.comp and raycast/src/skip_maps.cpp, both in float): the table
 * index range of a value interval is widened by this many entries against float rounding
 * between the occupancy pass and the ray caster. */
BR_CONST(float, BR_OCCUPANCY_MARGIN, 0.01f);
/* What skip_occupancy.comp classifies a region against (its br_grid.w). */
BR_CONST(int, BR_OCCUPANCY_TABLE, 0);   /* the 1D table: alpha > 0 anywhere in [min, max] */
BR_CONST(int, BR_OCCUPANCY_ISO, 1);     /* the isosurface: min <= iso <= max */
BR_CONST(int, BR_OCCUPANCY_TABLE2D, 2); /* the 2D table, over [min, max] x [0, gradient bound] */
/* Largest distance a skip map stores (8 bits): "at least this far" (skip_distance.comp and
 * chebyshevDistance()). */
BR_CONST(int, BR_MAX_DISTANCE, 255);

/* Workgroup sizes: the ray caster (one invocation per pixel, a square), the skip-map passes
 * over regions or bricks (one invocation per cell, a cube) and over scanlines (a line). */
BR_CONST(int, BR_RAYCAST_GROUP, 8);
BR_CONST(int, BR_SKIP_CELL_GROUP, 4);
BR_CONST(int, BR_SKIP_LINE_GROUP, 64);
BR_CONST(int, BR_PREINT_GROUP, 16); /* the table build: one invocation per entry, a square */

/* Uniform block of one frame (binding BR_BIND_PARAMS). Box coordinates: voxel centres at
 * i + 0.5, the volume is [0, dims]. The ray parameter t is world distance from the eye, and
 * samples lie at t_i = i * dt. */
struct BrRenderParams {
    BR_VEC4 camForward;    /* world; w: tan(fov / 2) */
    BR_VEC4 camRight;      /* world; w: aspect (width / height) */
    BR_VEC4 camUp;         /* world; w: unused */
    BR_VEC4 eyeBox;        /* eye in box coordinates; w: dt (world units) */
    BR_VEC4 invSpacing;    /* 1 / spacing per axis; w: step in voxels (opacity correction) */
    BR_VEC4 boxDims;       /* dims as floats; w: early-termination opacity (>= 1: off) */
    BR_VEC4 tfMap;         /* x, y: tf coordinate = normalised sample * x + y; z: table size;
                            * w (BR_TF2D): gradient coordinate per normalised unit per voxel */
    BR_VEC4 atlasInvSize;  /* 1 / atlas size in texels; w: unused */
    BR_IVEC4 imageSize;    /* x, y: width, height; z: interpolation mode; w: 0, or jitter on
                            * with frame w - 1 (br_jitter) */
    BR_IVEC4 volumeDims;   /* voxels per axis */
    BR_IVEC4 brick;        /* x: brick size B, y: apron A, z: slot edge B + 2A */
    BR_IVEC4 gridDims;     /* bricks per axis */
    BR_IVEC4 skip;         /* x: method, y: mode, z: region size R, w: flags */
    BR_IVEC4 regionDims;   /* xyz: regions per axis; w (BR_FLAG_LEVEL_MAPS): the level maps'
                            * level axis in bits 0-1 and octant axis in bits 2-3 */
    BR_IVEC4 octantStride; /* xyz: offset between octant maps in the stacked texture */
    BR_VEC4 modeParams; /* x: iso value (normalised), y: normalised units per data unit, z: gradient
                           offset (voxels) */
    BR_VEC4 light;      /* xyz: unit vector towards the light (world); w: specular exponent */
    /* Levels of detail and residency feedback (BR_LOD variants only). */
    BR_IVEC4 residency; /* x: frame stamp (>= 1), y: requests, z: used capacity, w: levels */
    BR_IVEC4 pool; /* xy: slots per axis x and y; z: level shift added to every sample's level */
    BR_VEC4 lodParams; /* x: pixel footprint per unit t, in level-0 voxels (of the largest spacing);
                          y: LOD bias */
    BR_IVEC4 levelGrid[BR_MAX_LEVELS];    /* xyz: bricks per axis of level k; w: its first z in the
                                             page table */
    BR_IVEC4 levelDims[BR_MAX_LEVELS];    /* xyz: voxels per axis of level k */
    BR_IVEC4 levelRegions[BR_MAX_LEVELS]; /* BR_FLAG_LEVEL_MAPS, k >= 1: xyz: regions per axis
                                             of level k's maps; w: their origin along the
                                             level axis of the stacks
                                             (bits 0-15), log2 of their region edge in
                                             level-0 voxels (from bit 16) */
    /* A part of a distributed frame (BR_PART variants only): the box [partLo, partHi) in box
     * coordinates whose lattice samples this part takes (infinite on the volume's outer faces,
     * so that parts tiling space take every sample exactly once); w: the band of image rows
     * drawn, [partLo.w, partHi.w). */
    BR_VEC4 partLo;
    BR_VEC4 partHi;
    /* Long steps where opacity is low (BR_ADAPTIVE variants only): x, y: table coordinate =
     * data value * x + y; z: table size; w: unused. */
    BR_VEC4 adaptive;
};

/* Bindings. */
BR_CONST(int, BR_BIND_PARAMS, 0); /* uniform block BrRenderParams */
BR_CONST(int, BR_BIND_TF, 1);     /* storage: vec4 table[] */
BR_CONST(int, BR_BIND_STATS, 2);  /* storage: uint counters[BR_STAT_COUNT * BR_STAT_LANES] */
BR_CONST(int, BR_BIND_DEBUG, 3);  /* storage: test read-back */
BR_CONST(int, BR_BIND_TF2D, 4);   /* storage: vec4 table2d[BR_TF2D_VALUES * BR_TF2D_GRADIENTS] */
/* The pre-integrated table (vec4 table[N * N], see above): the 2D table's binding, since a frame
 * uses one or the other, never both; its build pass keeps the prefix sums (dvec4 prefix[N]: the
 * integral of sigma and of sigma * c up to each entry) at storage binding 0, as the occupancy
 * pass keeps its prefix (no ray-casting storage block uses 0). */
BR_CONST(int, BR_BIND_PREINT, 4);
BR_CONST(int, BR_BIND_PREINT_PREFIX, 0);
/* Adaptive steps (BR_ADAPTIVE, which excludes the 2D table and pre-integration, so it takes
 * their binding): uint prefix[BR_ADAPTIVE_SHIFTS][size + 1], row s - 1 the prefix sums over the
 * step-corrected table of (alpha > 1 - (1 - E)^(1 / 2^s)) (adaptive_step.h). */
BR_CONST(int, BR_BIND_ADAPTIVE, 4);
BR_CONST(int, BR_ADAPTIVE_SHIFTS, 4); /* long steps of up to 2^4 lattice steps */
/* Residency feedback: uint fb[2 + requests + used]: fb[0] requests appended, fb[1] used slots
 * appended (both may exceed the capacities; only the first entries are stored), then the
 * request list (missing-brick payloads) and the used list (slot indices). */
BR_CONST(int, BR_BIND_FEEDBACK, 5);
BR_CONST(int, BR_BIND_REQUEST_STAMPS,
         6); /* storage: uint per brick id, the last frame it was requested */
BR_CONST(int, BR_BIND_USED_STAMPS, 7); /* storage: uint per slot, the last frame it was used */
BR_CONST(int, BR_UNIT_ATLAS, 0);       /* sampler3D: brick pool atlas (or the dense volume) */
BR_CONST(int, BR_UNIT_PAGE_TABLE, 1);  /* usampler3D: page directory */
BR_CONST(int, BR_UNIT_CONSTANTS, 2);   /* sampler3D: constant brick values */
BR_CONST(int, BR_UNIT_MINMAX, 3);      /* sampler3D rg32f: region min/max, data units */
BR_CONST(int, BR_UNIT_OCCUPANCY, 4);   /* usampler3D: region occupancy */
BR_CONST(int, BR_UNIT_BRICK_OCC, 5);   /* usampler3D: brick occupancy */
BR_CONST(int, BR_UNIT_DISTANCE, 6); /* usampler3D: isotropic (or voxel-classified) distance map */
BR_CONST(int, BR_UNIT_OCTANTS, 7);  /* usampler3D: the 8 octant maps stacked (octantStride) */
BR_CONST(int, BR_UNIT_PAGE_BLOCKS, 8);    /* usampler3D: the page table's block atlas */
BR_CONST(int, BR_UNIT_LEVEL_DISTANCE, 9); /* usampler3D: levels 1.. isotropic maps stacked */
BR_CONST(int, BR_UNIT_LEVEL_OCTANTS, 10); /* usampler3D: levels 1.. octant maps stacked */
BR_CONST(int, BR_IMAGE_OUTPUT, 0);        /* image2D rgba32f */
BR_CONST(int, BR_IMAGE_DEPTH, 1); /* image2D r32f: depth (world distance) of the first hit */
/* BR_PART variants: MIP writes each ray's maximum (the compositor picks the largest); with
 * BR_FLAG_RESUME the frame in front of the part is read back in. */
BR_CONST(int, BR_IMAGE_PART_VALUE, 2);   /* image2D r32f, written */
BR_CONST(int, BR_IMAGE_RESUME, 3);       /* image2D rgba32f, read: premultiplied RGBA so far */
BR_CONST(int, BR_IMAGE_RESUME_DEPTH, 4); /* image2D r32f, read: depth so far (written form) */
/* The skip-map passes (skip_*.comp): each reads one r8ui map and writes another. The occupancy
 * pass reads the region min/max at BR_UNIT_MINMAX and the table's alpha prefix sum (or summed
 * area) at storage binding 0, which no ray-casting storage block uses (BR_BIND_PARAMS is a
 * uniform block). */
BR_CONST(int, BR_IMAGE_MAP_IN, 0);      /* uimage3D r8ui: the map a pass reads */
BR_CONST(int, BR_IMAGE_MAP_OUT, 1);     /* uimage3D r8ui: the map a pass writes */
BR_CONST(int, BR_BIND_ALPHA_PREFIX, 0); /* storage: uint prefix[] of (alpha > 0) */

#ifdef __cplusplus
static_assert(((BR_PAGE_CONSTANT << BR_PAGE_KIND_SHIFT) | BR_PAGE_PAYLOAD_MASK) < BR_DIR_BLOCK &&
                  (BR_PAGE_RESIDENT << BR_PAGE_KIND_SHIFT) >= BR_DIR_BLOCK,
              "a uniform directory entry (Empty or Constant) must leave BR_DIR_BLOCK clear");
static_assert(sizeof(BrRenderParams) == (23 + 3 * BR_MAX_LEVELS) * 16,
              "BrRenderParams must stay std140-compatible");
}  // namespace brickray::shared
#endif

#undef BR_CONST
#undef BR_FUNC

/* Defaults for shaders compiled without a variant (tests, voxel classification). */
#ifndef __cplusplus
#ifndef BR_INTERP
#define BR_INTERP BR_INTERP_LINEAR
#endif
#ifndef BR_METHOD
#define BR_METHOD BR_METHOD_NONE
#endif
#ifndef BR_MODE
#define BR_MODE BR_MODE_DVR
#endif
#ifndef BR_COUNT_EMPTY
#define BR_COUNT_EMPTY 0
#endif
#ifndef BR_LOD
#define BR_LOD 0
#endif
#ifndef BR_TF2D
#define BR_TF2D 0 /* 1: DVR classifies by (value, gradient magnitude) with the 2D table */
#endif
#ifndef BR_PREINT
#define BR_PREINT 0 /* 1: DVR composites each segment from the pre-integrated table */
#endif
#ifndef BR_PART
#define BR_PART 0 /* 1: one part of a distributed frame (BrRenderParams::partLo, partHi) */
#endif
#ifndef BR_PROFILE
#define BR_PROFILE 0 /* 1: clock ticks per phase into the stats (BR_STAT_PHASE_*) */
#endif
#ifndef BR_ADAPTIVE
#define BR_ADAPTIVE 0 /* 1: DVR takes long steps where opacity is low (adaptive_step.h) */
#endif
#endif
#endif /* BR_SHARED_H */
