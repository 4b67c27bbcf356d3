"""What the notebooks show: figures, tables, widgets, exercises and the capstone. Nothing below imports it."""
