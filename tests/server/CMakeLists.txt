# tests for server
