<?xml version="1.0"?>
<WindowElement><Optical><Layer><DataDefinition><IncidentDataStructure>Columns</IncidentDataStructure>
<AngleBasis><AngleBasisName>Huge</AngleBasisName><AngleBasisBlock><nPhis>1</nPhis><ThetaBounds><LowerTheta>0</LowerTheta><UpperTheta>30</UpperTheta></ThetaBounds></AngleBasisBlock><AngleBasisBlock><nPhis>100000</nPhis><ThetaBounds><LowerTheta>30</LowerTheta><UpperTheta>60</UpperTheta></ThetaBounds></AngleBasisBlock><AngleBasisBlock><nPhis>100000</nPhis><ThetaBounds><LowerTheta>60</LowerTheta><UpperTheta>90</UpperTheta></ThetaBounds></AngleBasisBlock></AngleBasis></DataDefinition>
<WavelengthData><Wavelength>Visible</Wavelength><WavelengthDataBlock>
<WavelengthDataDirection>Transmission Front</WavelengthDataDirection>
<ColumnAngleBasis>Huge</ColumnAngleBasis><RowAngleBasis>Huge</RowAngleBasis>
<ScatteringData>1 2 3</ScatteringData></WavelengthDataBlock></WavelengthData></Layer></Optical></WindowElement>
