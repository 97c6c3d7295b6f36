"""Pure analysis functions: arrays in, arrays or numbers out (DESIGN.md section 4)."""
