# tests for procedural
