<?xml version="1.0" encoding="UTF-8"?>
<maryxml xmlns="http://mary.dfki.de/2002/MaryXML" version="0.4" xml:lang="en-US">
 <p>
  <s>
   <prosody emotion="a=0,e=0,p=0" pitch="+0%" pitch-dynamics="-15%" range="4st" range-dynamics="-40%" preferred-accent-shape="rising" accent-slope="+0%" accent-prominence="+0%" preferred-boundary-type="high" rate="+0%" number-of-pauses="+0%" pause-duration="+0%" vowel-duration="+0%" nasal-duration="+0%" liquid-duration="+0%" plosive-duration="+0%" fricative-duration="+0%" volume="50">
    <phrase>
     <t ph="'haI" pos="NN" accent="L+H*" g2p_method="lexicon">Hi<syllable ph="haI" stress="1" accent="L+H*">
       <ph p="h" d="67" end="67"/>
       <ph p="aI" d="140" end="207" f0="(50,125)"/>
      </syllable>
     </t>
     <t ph="'DEr" pos="RB" g2p_method="lexicon">there<syllable ph="DEr" stress="1">
       <ph p="D" d="85" end="292"/>
       <ph p="E" d="117" end="409" f0="(50,101)"/>
       <ph p="r" d="78" end="487" f0="(100,85)"/>
      </syllable>
     </t>
     <t pos=".">.</t>
     <boundary breakindex="6" tone="L-L%" duration="1e12"/>
    </phrase>
   </prosody>
  </s>
 </p>
</maryxml>
