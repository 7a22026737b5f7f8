"""Robot models: the Robot type, the catalog and robot specs."""

from .catalog import CatalogEntry, ModelParameter, catalog, make_robot, parse_robot_spec, register
from .robot import JointLimits, Robot

__all__ = ["Robot", "JointLimits", "make_robot", "parse_robot_spec", "catalog", "register",
           "CatalogEntry", "ModelParameter"]
