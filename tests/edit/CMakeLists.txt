# tests for edit
