# Downstream
