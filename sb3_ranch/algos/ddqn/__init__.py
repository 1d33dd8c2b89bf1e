from sb3_ranch.algos.ddqn.ddqn import DDQN
from sb3_ranch.algos.ddqn.policies import CnnPolicy, MlpPolicy, MultiInputPolicy

__all__ = ["DDQN", "CnnPolicy", "MlpPolicy", "MultiInputPolicy"]
