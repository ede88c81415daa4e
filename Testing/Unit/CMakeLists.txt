# Unit
