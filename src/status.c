#include "radreg/types.h"

const char *rr_status_str(rr_status s)
{
    switch (s) {
    case RR_OK: return "ok";
    case RR_E_ARG: return "bad argument";
    case RR_E_NONFINITE: return "non-finite input";
    case RR_E_RANGE: return "range not positive";
    case RR_E_ILLCOND: return "ill-conditioned (target near zenith)";
    case RR_E_IMPLAUSIBLE: return "sample beyond plausibility bound";
    case RR_E_CONFIG: return "invalid configuration";
    case RR_E_FULL: return "capacity exhausted";
    case RR_E_TIME: return "timestamp out of order";
    case RR_E_NOPAIR: return "no pair";
    case RR_E_EMPTY: return "no estimate yet";
    case RR_E_STATE: return "inconsistent state";
    }
    return "unknown status";
}
