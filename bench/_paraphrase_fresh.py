"""Fresh held-back paraphrase set for issue 16 (query words -> the object class a user means).

Who / how: written by hand on 2026-12-17 by the issue-16c helper session, from everyday usage (how people ask a
home or office robot for things), WITHOUT looking at the query matcher (mapper/vocab/), its vocabulary data, the
existing paraphrase set (bench/_paraphrase_pairs.py) or its benchmark results. The only inputs were the class labels
of the simulated rooms (mapper/sim/) and the 80 COCO class names. Lines whose query also occurs in the existing set
were then deleted mechanically (a script compared each lowercased query with every string, line and "=>"-part of
the existing module, class names included, and reported only counts: 176 pairs and 125 absent probes removed), so
this set shares no query string with the tuning data.

Line format of FRESH_PAIRS[scene] (one pair per line):

    <kind> <query> => <intended class>

kind: syn (synonym / paraphrase / description), hyper (more general word), hypo (more specific word), mod (with
modifiers: colour, size, material, position), typo (1-2 edit typing errors), loan (another language's or dialect's
word that English speakers use), var (plural, capitalisation, extra words). The intended class is exactly one of
that scene's labels. The query is everything between the kind and " => ".

FRESH_ABSENT[scene]: one query per line naming an everyday object the scene does not hold (for coco: not one of the
80 classes), near misses included; a good matcher answers each with no objects.
"""
from __future__ import annotations

from dataclasses import dataclass

KINDS = ("syn", "hyper", "hypo", "mod", "typo", "loan", "var")

# The labels are the first set's (the simulator's rooms and COCO); only the queries had to be written apart.
from ._paraphrase_pairs import SCENE_LABELS  # noqa: E402

FRESH_PAIRS: dict[str, str] = {
    "office": """
loan secretaire => desk
loan credenza => cabinet
loan mobile pedestal => cabinet
loan flask => water bottle
loan waste-paper basket => trash bin
hyper waste receptacle => trash bin
hyper mobile device => tablet
hyper drinkware => water bottle
hyper light source => lamp
hypo kneehole desk => desk
syn writing table => desk
syn work surface where i type => desk
syn pc display => desktop monitor
syn external screen => desktop monitor
syn chair with wheels => office chair
syn shelves with books on them => bookshelf
syn bag you carry on your back => backpack
syn drinks bottle => water bottle
syn touchscreen slate => tablet
syn storage cupboard => cabinet
hyper greenery => plant
hyper lighting => lamp
hyper shelving => bookshelf
hypo gaming chair => office chair
hypo standing desk => desk
hypo inkjet => printer
hypo succulent => plant
hypo monstera => plant
hypo lcd monitor => desktop monitor
hypo hiking pack => backpack
mod the grey mesh swivel chair => office chair
mod big white board on the wall => whiteboard
mod small green plant by the window => plant
mod tall wooden bookshelf => bookshelf
mod black printer in the corner => printer
mod blue water bottle on the desk => water bottle
mod the lamp on the desk => lamp
mod the monitor on the desk => desktop monitor
mod the bin under the desk => trash bin
mod grey metal filing cabinet => cabinet
mod large round meeting table => table
mod red backpack on the chair => backpack
mod the tablet lying next to the keyboard => tablet
mod the wooden desk by the window => desk
typo deks => desk
typo montior => desktop monitor
typo whitebaord => whiteboard
typo bookshef => bookshelf
typo water botle => water bottle
typo tabelt => tablet
typo plnat => plant
typo lmap => lamp
typo trash bni => trash bin
typo priner => printer
loan VDU => desktop monitor
var find the printer => printer
var where is my backpack => backpack
var Whiteboards => whiteboard
var show me the trash bin please => trash bin
var where's the water bottle? => water bottle
var monitors => desktop monitor
var is there a tablet here => tablet
var the desk lamps => lamp
var any cabinets? => cabinet
var go to the plants => plant
""",
    "living": """
loan tableau => picture
loan gueridon => side table
hyper light source => lamp
hyper wall decoration => picture
hyper foliage => plant
hyper electronics => tv
syn davenport => sofa
syn sofa pillow => cushion
syn accent pillow => cushion
syn low table in front of the sofa => coffee table
syn low cabinet the tv sits on => tv stand
syn flat screen => tv
syn idiot box => tv
syn six-string => guitar
syn single seater chair with arms => armchair
syn framed photo => picture
syn flower holder => vase
hyper musical instrument => guitar
hyper stringed instrument => guitar
hyper greenery => plant
hyper screen => tv
hypo sectional => sofa
hypo fern => plant
hypo fiddle leaf fig => plant
hypo wingback chair => armchair
hypo oil painting => picture
hypo bolster => cushion
mod the big grey three-seater => sofa
mod glass coffee table in the middle of the room => coffee table
mod small table next to the sofa => side table
mod the tall lamp beside the armchair => lamp
mod blue ceramic vase on the shelf => vase
mod the picture above the sofa => picture
mod the cushion on the armchair => cushion
mod the plant next to the tv => plant
mod wooden tv stand under the television => tv stand
mod the leather armchair by the window => armchair
mod the guitar leaning against the wall => guitar
mod the black flatscreen on the wall => tv
typo sofs => sofa
typo cofee table => coffee table
typo tv stnad => tv stand
typo guiatr => guitar
typo sied table => side table
typo vsae => vase
typo picutre => picture
typo bookselfh => bookshelf
typo lampp => lamp
loan standard lamp => lamp
loan etagere => bookshelf
var where is the couch? => sofa
var find the coffee table => coffee table
var TVs => tv
var show me my guitar => guitar
var the lamps => lamp
var armchairs => armchair
var where are the pictures => picture
var Side-Table => side table
""",
    "bedroom": """
loan almirah => wardrobe
loan charpoy => bed
hypo cheval mirror => mirror
hyper reflective surface => mirror
hyper sleeping furniture => bed
hyper vegetation => plant
hyper light fixture => lamp
syn mattress => bed
syn place to sleep => bed
syn table next to the bed => nightstand
syn clothes cupboard => wardrobe
syn tall cabinet for clothes => wardrobe
syn homework desk => desk
syn schoolbag => backpack
syn bookbag => backpack
syn bag for my gym clothes => sports bag
syn notebook pc => laptop
hyper greenery => plant
hypo queen size bed => bed
hypo bunk bed => bed
hypo chromebook => laptop
hypo cactus => plant
hypo aloe vera => plant
hypo snake plant => plant
hypo full-length mirror => mirror
hypo folding chair => chair
hypo memory foam pillow => pillow
hypo canteen => water bottle
mod the lamp by the bed => lamp
mod the small plant on the desk => plant
mod white wicker basket full of clothes => laundry basket
mod the chair at the desk => chair
mod blue duffle bag on the floor => sports bag
mod the mirror on the wardrobe door => mirror
mod the pillow on the bed => pillow
mod metal water bottle on the nightstand => water bottle
mod big wooden wardrobe => wardrobe
mod small white nightstand => nightstand
mod the wooden chair => chair
mod black backpack hanging on the chair => backpack
mod the unmade bed => bed
typo wardorbe => wardrobe
typo labtop => laptop
typo laptpo => laptop
typo chiar => chair
typo laundry bakset => laundry basket
typo sprots bag => sports bag
typo wtaer bottle => water bottle
typo dsek => desk
typo lamo => lamp
loan futon => bed
loan bidon => water bottle
loan wash basket => laundry basket
loan bergen => backpack
var where is my laptop => laptop
var find the mirror => mirror
var show me the laundry basket => laundry basket
var Night-Stand => nightstand
var where did i leave my water bottle => water bottle
var the chairs => chair
var Sports Bags => sports bag
var go to the desk please => desk
""",
    "coco": """
syn somebody => person
syn pushbike => bicycle
syn jet plane => airplane
syn passenger jet => airplane
syn city bus => bus
syn pickup => truck
syn fireplug => fire hydrant
syn octagonal red sign => stop sign
syn pay station for parking => parking meter
syn pooch => dog
hypo grizzly => bear
syn striped horse => zebra
syn snow skis => skis
syn bat for baseball => baseball bat
syn stemware => wine glass
syn table knife => knife
hypo sub => sandwich
syn wiener => hot dog
syn pizza pie => pizza
syn stuffed bear => teddy bear
hyper citrus fruit => orange
hyper timepiece => clock
hyper watercraft => boat
hyper canine => dog
hyper feline => cat
hyper equine => horse
hyper bovine => cow
hyper neckwear => tie
hyper baggage => suitcase
hyper cruciferous vegetable => broccoli
hyper root vegetable => carrot
hypo sparrow => bird
hypo labrador => dog
hypo tabby => cat
hypo granny smith => apple
hypo blood orange => orange
hypo cupcake => cake
hypo clutch bag => handbag
hypo paring knife => knife
hypo espresso cup => cup
hypo flip phone => cell phone
hypo pop-up toaster => toaster
hypo chef's knife => knife
hypo pepperoni pizza => pizza
hypo freight train => train
hypo jumbo jet => airplane
mod red double-decker bus => bus
mod yellow taxi cab => car
mod green glass wine bottle => bottle
mod big african elephant => elephant
mod tall spotted giraffe => giraffe
mod black and white cow in the field => cow
mod small white coffee cup => cup
mod ripe yellow banana => banana
mod red apple on the table => apple
mod the stainless steel fridge => refrigerator
mod the wooden chair in the kitchen => chair
mod big colourful kite in the sky => kite
mod black umbrella by the door => umbrella
mod the brown teddy bear on the bed => teddy bear
mod the knife next to the fork => knife
mod silver fork => fork
mod wooden spoon => spoon
mod glazed donut with sprinkles => donut
mod the clock on the kitchen wall => clock
mod the toothbrush by the sink => toothbrush
mod the vase on the dining table => vase
mod wireless mouse next to the laptop => mouse
mod white porcelain toilet => toilet
typo persn => person
typo bicyle => bicycle
typo airplnae => airplane
typo trian => train
typo elepahnt => elephant
typo girafe => giraffe
typo zebar => zebra
typo suitcsae => suitcase
typo frisbe => frisbee
typo snowbaord => snowboard
typo tennis rackt => tennis racket
typo wine glas => wine glass
typo brocoli => broccoli
typo carot => carrot
typo piza => pizza
typo donught => donut
typo microwvae => microwave
typo keybaord => keyboard
typo scisors => scissors
typo toothbrsh => toothbrush
typo tedy bear => teddy bear
typo lpatop => laptop
loan coach => bus
loan moggy => cat
loan valise => suitcase
loan cravat => tie
loan chesterfield => couch
loan mobile => cell phone
loan handphone => cell phone
loan gateau => cake
loan panini => sandwich
loan calabrese => broccoli
var Where is the dog? => dog
var find the bicycles => bicycle
var Horses => horse
var show me the sheep => sheep
var Bowls => bowl
var The Bench => bench
var Cups => cup
var some oranges => orange
var where's the remote? => remote
var find a chair for me => chair
var Potted Plants => potted plant
var the ovens => oven
var is there a toaster => toaster
var Kites => kite
var Skateboards => skateboard
var Bears => bear
var find my phone => cell phone
""",
}

FRESH_ABSENT: dict[str, str] = {
    "office": """
label maker
hole punch
desk fan
foosball table
vending machine
first aid kit
wall calendar
cork noticeboard
flip chart
pencil sharpener
tape dispenser
ring binder
rolodex
webcam
docking station
power strip
extension cord
mini fridge
espresso machine
projector screen
mouse pad
wireless headset
conference phone
whiteboard marker
whiteboard eraser
ream of printer paper
ink cartridge
water dispenser
paper towel dispenser
clipboard
glue stick
laptop bag
guest sofa
desk phone
coffee machine
paper shredder
coat rack
picture frame
ballpoint pen
water cooler
""",
    "living": """
cuckoo clock
grandfather clock
coat stand
rocking horse
birdcage
dog basket
cat tree
soundbar
subwoofer
dvd player
vinyl records
harp
cello
saxophone
drum set
chess set
jigsaw puzzle
magazine
newspaper
photo album
persian carpet
lace curtains
wood stove
log basket
wall mirror
umbrella stand
bar stool
baby playpen
tissue box
ashtray
candlestick
air purifier
humidifier
robot vacuum
smoke detector
thermostat
wifi router
game controller
drum kit
speaker
game console
bean bag
blanket
fruit bowl
fish tank
radio
record player
board game
vacuum cleaner
telephone
""",
    "bedroom": """
hot water bottle
sleeping bag
cradle
chest of drawers
quilt
bedspread
makeup bag
clothes rail
shoe box
music box
jewellery box
piggy bank
globe
doll house
toy chest
baby monitor
e-reader
kindle
smartwatch
phone charger
gaming console
desktop computer
radiator
fan heater
air conditioner
curtain rod
window blinds
scented candle
plastic shopping bag
garment bag
guitar case
poster
photo frame
dresser
crib
duvet
slippers
coat hanger
jewelry box
perfume bottle
ironing board
space heater
shoe rack
yoga mat
dumbbells
""",
    "coco": """
garden hose
mailbox
shopping cart
street lamp
traffic cone
bus shelter
door
window
pen
pencil
wallet
sneaker
broom
vacuum cleaner
blender
dishwasher
washing machine
frying pan
plate
teapot
pumpkin
grapes
cucumber
cheese
taco
sushi
croissant
cookie
ice cream
pig
goat
deer
turtle
frog
butterfly
spider
wheelchair
baby stroller
balloon
golf club
hockey stick
dumbbell
hammer
screwdriver
shovel
lawn mower
faucet
towel
toothpaste
hairbrush
razor
radiator
""",
}


@dataclass(frozen=True)
class FreshPair:
    """One held-back query: `query` as typed, the class it means in `scene`, and its `kind` (see KINDS)."""

    scene: str
    kind: str
    query: str
    intended_class: str


def fresh_pairs() -> list[FreshPair]:
    """Every FRESH_PAIRS line as a FreshPair, in file order; a malformed line raises ValueError naming it."""
    pairs: list[FreshPair] = []
    for scene, block in FRESH_PAIRS.items():
        for line in block.strip().splitlines():
            head, sep, cls = line.partition(" => ")
            kind, _, query = head.partition(" ")
            if not sep or kind not in KINDS or not query.strip() or cls.strip() not in SCENE_LABELS[scene]:
                raise ValueError(f"bench/_paraphrase_fresh.py: bad {scene} line {line!r}")
            pairs.append(FreshPair(scene=scene, kind=kind, query=query.strip(), intended_class=cls.strip()))
    return pairs


def fresh_absent() -> list[tuple[str, str]]:
    """Every FRESH_ABSENT line as (scene, query), in file order."""
    return [(scene, q.strip()) for scene, block in FRESH_ABSENT.items() for q in block.strip().splitlines()]
