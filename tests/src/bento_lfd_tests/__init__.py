"""Support code for the stack's cross-package tests."""
