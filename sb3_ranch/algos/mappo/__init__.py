from sb3_ranch.algos.mappo.mappo import MAPPO
from sb3_ranch.algos.mappo.policies import KeysExtractor, MAPPOPolicy, MultiInputPolicy, SplitMlpExtractor
from sb3_ranch.algos.mappo.state_vec_env import RobotStateVecEnv, make_robot_state_vec_env

__all__ = [
    "MAPPO",
    "KeysExtractor",
    "MAPPOPolicy",
    "MultiInputPolicy",
    "RobotStateVecEnv",
    "SplitMlpExtractor",
    "make_robot_state_vec_env",
]
