"""The methods that change training: behaviour cloning and its BC term, critic pre-heating, a separate
actor learning rate, IBRL and DAgger, with ``actor_critic`` (which parameters are an algorithm's actor
and critic) beneath them.
"""
