# tests for editor
