from sb3_ranch.algos.matd3.matd3 import MATD3, RobotActionNoise
from sb3_ranch.algos.matd3.policies import CentralisedCritic, MATD3Policy, MultiInputPolicy, SharedActor

__all__ = ["MATD3", "CentralisedCritic", "MATD3Policy", "MultiInputPolicy", "RobotActionNoise", "SharedActor"]
