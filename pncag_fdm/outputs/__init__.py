"""What is written: run folders, figures, exports, and a campaign's part files."""
