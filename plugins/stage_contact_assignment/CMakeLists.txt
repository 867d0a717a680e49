creepdem_add_plugin(contact_assignment SOURCES contact_assignment.cpp)
# The platen contact law the stage assigns to particle-platen contacts (an ordinary contact plugin).
creepdem_add_plugin(platen SOURCES platen_contact.cpp)
