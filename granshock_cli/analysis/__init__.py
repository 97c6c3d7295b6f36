"""Pure analysis functions: arrays in, arrays or numbers out (docs/analysis.md)."""
