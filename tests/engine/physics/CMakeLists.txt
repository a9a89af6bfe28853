# tests for engine/physics
