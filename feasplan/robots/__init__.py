"""Robot models: the Robot type, its joint limits, the catalog and robot specs."""

from .catalog import catalog, make_robot, register
from .limits import JointLimits
from .robot import Robot
from .spec import CatalogEntry, ModelParameter, catalog_model, parse_robot_spec

__all__ = ["Robot", "JointLimits", "make_robot", "parse_robot_spec", "catalog", "register",
           "catalog_model", "CatalogEntry", "ModelParameter"]
