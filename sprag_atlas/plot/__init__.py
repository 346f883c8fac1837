"""Pictures of atlas files. Plot functions take a matplotlib Axes and compute no physics."""
