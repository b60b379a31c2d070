// cli/synthesize_job.h — the "synthesize" job: a trace as the rig would
// record it (simulation + sampling + noise + encoder quantisation), written
// as trace.csv with a sidecar trace.json saying exactly how it was made.
#ifndef STICKSLIP_CLI_SYNTHESIZE_JOB_H_
#define STICKSLIP_CLI_SYNTHESIZE_JOB_H_

#include "job.h"

namespace stickslip::cli {

JobKind SynthesizeJobKind();

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_SYNTHESIZE_JOB_H_
