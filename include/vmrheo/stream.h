/* vmrheo: the Philox noise streams, one id per purpose.
 *
 * The thermal noise of step k is drawn from (seed, stream, k): two runs of
 * the same seed on the same stream draw the same numbers step for step. Each
 * protocol therefore draws from a stream of its own, so that a production
 * run restarted at step 0 does not replay the hot run of its preparation,
 * and independent points of a flow curve or sweep do not share noise. The
 * values are part of the results' reproducibility: they never change.
 */
#ifndef VMRHEO_STREAM_H
#define VMRHEO_STREAM_H

#ifdef __cplusplus
extern "C" {
#endif

enum vmr_stream {
    /* a production run (vmr_prepare_start_run, a flow curve continued from
     * point to point); the default of a new simulation */
    VMR_STREAM_RUN = 1,
    /* the random seed points of the initial Voronoi tessellation; reserved,
     * vmr_sim_set_noise_stream refuses it */
    VMR_STREAM_TESSELLATION = 2,
    /* the hot run of the preparation protocol (vmr_prepare) */
    VMR_STREAM_PREPARE = 3,
    /* point i of a sweep, or of a flow curve whose points start from the
     * prepared state, draws from VMR_STREAM_POINT_BASE + i */
    VMR_STREAM_POINT_BASE = 16,
    /* The draws of the active models (docs/physics.md "Active tissues") take
     * one of these ids ORed with the run's thermal noise stream (which must
     * therefore stay below 2^28), so that every point of a sweep has active
     * noise of its own and no active draw meets a thermal one: */
    VMR_STREAM_ACTIVE_INIT = 0x10000000,  /* initial polarities (uniform) and AOUP forces (stationary) */
    VMR_STREAM_POLARITY = 0x20000000,     /* the rotational diffusion of the polarities, per step */
    VMR_STREAM_ACTIVE_NOISE = 0x30000000, /* the AOUP force's own increment, per step */
    VMR_STREAM_ACTIVE_NOISE2 = 0x40000000, /* the AOUP force's integral over the step, per step */
    VMR_STREAM_ACTIVE_MASK = 0x70000000   /* the bits the ids above use */
};

#ifdef __cplusplus
}
#endif
#endif
