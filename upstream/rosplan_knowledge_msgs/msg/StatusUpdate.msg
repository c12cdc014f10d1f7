# Published by the knowledge base whenever its state changes.
string last_update_client
time last_update_time
