"""mpdrake.systems"""
