"""mpdrake.diagrams"""
