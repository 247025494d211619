# Godot 4: react to motif's segment events over its WebSocket (docs/PROTOCOL.md).
# Attach to any node; start `motif run --config config/default.toml` (or `motif demo`) first.
# Not run by the tests (no Godot on the CI machine); the Python subscriber beside it is.
extends Node

@export var url := "ws://127.0.0.1:9101/events?types=segment,onset"
var socket := WebSocketPeer.new()

func _ready() -> void:
	var err := socket.connect_to_url(url)
	if err != OK:
		push_error("motif: cannot connect to %s (%s)" % [url, err])

func _process(_delta: float) -> void:
	socket.poll()
	if socket.get_ready_state() != WebSocketPeer.STATE_OPEN:
		return
	while socket.get_available_packet_count() > 0:
		var event = JSON.parse_string(socket.get_packet().get_string_from_utf8())
		if event == null:
			continue
		match event["event"]:
			"segment":
				on_segment(event["performer"], event["action"], event["style"], event["confidence"],
					event.get("style_familiarity"))
			"onset":
				print("motif: %s started to %s" % [event["performer"], event["action"]])

func on_segment(performer: String, action: String, style, confidence: float, style_familiarity) -> void:
	# Below 0.01 the style is unlike its training clips (a performer the model never saw):
	# react to the action only. null: the model file has no training scores.
	if style_familiarity != null and style_familiarity < 0.01:
		style = null
	# React here: play an animation, change the music, spawn an effect...
	print("motif: %s did %s (%s), confidence %.2f" % [performer, action, style, confidence])
