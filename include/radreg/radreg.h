/** @file
 * radreg: radar bias registration for shipborne sensor fusion.
 * Umbrella header of the core library (libradreg). Conventions (frames,
 * angles, units, status codes) are stated once, in radreg/types.h.
 *
 *   geometry.h   spherical <-> ENU, the Jacobian C(k)
 *   sample.h     bias samples (linearised, exact)
 *   igmsr.h      IGMSR, the paper's estimator
 *   msr.h ls.h kf.h   the baselines: MSR, LS / RLS, KF
 *   igmsrt.h     IGMSR-T, our trend-following variant
 *   estimator.h  any of them behind one interface
 *   pairing.h    the plot pairing engine (time alignment, association,
 *                correction)
 *   abi.h        version, precision and type sizes at run time
 *
 * No global mutable state: every function touches only its arguments, so
 * different structs may be used from different threads or ISRs at once;
 * one struct needs one user at a time (radreg/types.h, docs/integrating.md).
 */
#ifndef RADREG_RADREG_H
#define RADREG_RADREG_H

#include "radreg/abi.h"
#include "radreg/cvkf.h"
#include "radreg/estimator.h"
#include "radreg/igmsra.h"
#include "radreg/geometry.h"
#include "radreg/pairing.h"
#include "radreg/params.h"
#include "radreg/sample.h"
#include "radreg/types.h"

#endif
