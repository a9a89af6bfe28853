# tests for engine/planner
