# The record of one grasp trial: what was tried, by which rule, and what happened.
# One message per trial on /cassl/trials; the bags of a session hold every trial, failed ones included.

# Phases of Algorithm 1.
uint8 PHASE_SENSITIVITY=0     # quasi-random batch (CL0 data)
uint8 PHASE_CURRICULUM=1      # a curriculum stage
uint8 PHASE_BASELINE=2        # data collection for a baseline (random exploration, staged learning, ...)
uint8 PHASE_EVALUATION=3      # test-set evaluation, never trained on

# Rule that chose each control (sampling_rules[i], same order as GraspControls.bins).
uint8 RULE_QUASI_RANDOM=0     # Sobol design point
uint8 RULE_RANDOM=1           # uniform random
uint8 RULE_GREEDY=2           # the model's best bin
uint8 RULE_EPSILON_RANDOM=3   # random branch of epsilon-greedy
uint8 RULE_UNCERTAINTY=4      # argmax_j p(1-p)
uint8 RULE_FIXED=5            # given by the caller

# Outcomes.
uint8 OUTCOME_SUCCESS=0
uint8 OUTCOME_MISSED=1        # fingers closed without holding the object
uint8 OUTCOME_SLIPPED=2       # held at first, lost during lift or shake
uint8 OUTCOME_COLLISION=3     # hand or arm hit the table or object on approach
uint8 OUTCOME_UNREACHABLE=4   # no inverse-kinematics solution for the grasp pose
uint8 OUTCOME_PLAN_FAILED=5   # no collision-free path found within the time budget
uint8 OUTCOME_NO_DETECTION=6  # perception found no object
uint8 OUTCOME_TIMEOUT=7       # a node did not answer in time (after retries)
uint8 OUTCOME_ERROR=8         # any other failure; see failure_detail

std_msgs/Header header        # stamp: trial end; frame_id: base_link
string session                # run folder / session name
uint32 trial_id               # unique and increasing within the session
uint8 phase
uint16 stage                  # curriculum stage k (0 for the sensitivity batch)
string dimension              # control learned in this stage ("" outside curriculum stages)
int32 design_row              # row in the Sobol design, -1 when the trial is not a design point
uint32 seed                   # seed used for this trial's placement and sampling

string object_id
geometry_msgs/Pose object_pose            # object pose at placement, base_link

DetectedObject detection
sensor_msgs/Image object_crop             # RGB crop around the detection (what the policy saw)
sensor_msgs/RegionOfInterest crop_roi     # where the crop lies in the full image
uint32 patch_x                            # chosen patch centre, full-image pixels (x_G)
uint32 patch_y                            # chosen patch centre, full-image pixels (y_G)

GraspControls controls
uint8[6] sampling_rules
geometry_msgs/Pose grasp_pose             # gripper pose at z_G, base_link
string model_id                           # checkpoint that chose the controls ("" if none)
float32[] probabilities                   # the chosen patch's p_ij, all bins of all controls in GraspControls
                                          # order (the policy's answer; empty if no model chose)

bool success
uint8 outcome
string failure_detail

# Wall-clock durations [s] of the trial's steps.
float64 perception_time
float64 policy_time
float64 planning_time
float64 execution_time
float64 total_time

string robot                  # namespace of the robot that ran it ("" for a graph of one); never decides what it does
