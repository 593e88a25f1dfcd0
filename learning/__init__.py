"""mpdrake.learning"""
